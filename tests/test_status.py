"""`nutshake status` on damaged and foreign progress records (offline)."""
from __future__ import annotations

import json
import os
import socket
import time

from nutshake.cli import simulation_status


def _record(folder, **fields):
    folder.mkdir(parents=True)
    (folder / "progress.json").write_text(json.dumps(
        {"stage": "shake", "status": "running", "total_steps": 100, "step": 50,
         "steps_per_period": 10, "updated": time.time(), **fields}))


def test_a_malformed_record_is_named_not_a_traceback(tmp_path):
    (tmp_path / "a" / "shake").mkdir(parents=True)
    (tmp_path / "a" / "shake" / "progress.json").write_text('{"stage": "shake", "sta')
    (tmp_path / "b" / "shake").mkdir(parents=True)
    (tmp_path / "b" / "shake" / "progress.json").write_text("[1, 2]")
    _record(tmp_path / "c" / "shake", updated="yesterday")
    rows = {r["path"].split("/")[-2]: r for r in simulation_status(tmp_path)}
    assert {k: r["status"] for k, r in rows.items()} == {"a": "unreadable", "b": "unreadable",
                                                         "c": "unreadable"}
    assert "progress.json unreadable" in rows["b"]["message"]


def test_a_job_on_another_host_is_not_called_killed(tmp_path):
    _record(tmp_path / "here" / "shake", pid=2 ** 22 + 12345, host=socket.gethostname())
    _record(tmp_path / "there" / "shake", pid=2 ** 22 + 12345, host="node-017")
    _record(tmp_path / "mine" / "shake", pid=os.getpid(), host=socket.gethostname())
    rows = {r["path"].split("/")[-2]: r for r in simulation_status(tmp_path)}
    assert rows["here"]["status"] == "failed"          # its pid is gone on this host
    assert rows["there"]["status"] == "running" and "node-017" in rows["there"]["message"]
    assert rows["mine"]["status"] == "running"


def test_ctrl_c_ends_a_command_with_a_line_not_a_traceback(monkeypatch, capsys):
    import argparse

    from nutshake import cli

    def interrupted(args):
        raise KeyboardInterrupt
    code = cli._dispatch(argparse.Namespace(command="status", func=interrupted), [])
    assert code == 130
    err = capsys.readouterr().err
    assert err.startswith("nutshake: interrupted.") and "Traceback" not in err
    assert "--unlock" in err


def test_nutshake_alone_lists_its_commands(capsys):
    from nutshake import cli
    assert cli.main([]) == 0
    out = capsys.readouterr().out
    for command in ("run", "status", "stop", "tables", "plan", "schema"):
        assert f"    {command} " in out
