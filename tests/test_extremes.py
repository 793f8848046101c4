"""The extremes matrix on small real scenes: each case runs clean or is refused up front."""
import shutil

import pytest

from nutshake.studies.extremes import CASES, run_case

pytestmark = pytest.mark.engine


@pytest.fixture(scope="module")
def beds(tmp_path_factory):
    """Settled beds shared by the cases that change only the shaking (Gamma, A, the lid):
    one pack and relaxation for all of them."""
    return tmp_path_factory.mktemp("beds")


@pytest.mark.parametrize("name", list(CASES))
def test_extreme_case(tmp_path, name, beds):
    if shutil.which("liggghts") is None:
        pytest.fail("LIGGGHTS is not installed: run `bash scripts/setup.sh`")
    row = run_case(name, tmp_path, beds=beds)
    assert row["outcome"] == row["expected"], row
    if row["outcome"] == "clean":
        assert row["escaped"] == 0
        assert row["max_overlap"] < 0.1
        assert row["max_ke"] < 10
    if row["outcome"] == "stopped":
        assert any(k in row["detail"] for k in ("checks.max_overlap", "left the container",
                                                "Lost atoms")), row["detail"]
