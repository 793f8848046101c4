# Each stage's view of the scene, recorded beside its outputs under a name keyed by its hash:
# an input of the stage, so that a changed view (a config or template edit) re-runs exactly
# that stage and those after it, from the results folder alone (nutshake.run.replaced).


rule bed_view:
    """The pack's or the relax's view of the bed's scene (and its templates' digest), keyed by its
    hash."""
    output:
        record=layout.view_file(BED_DIR, "{stage}", "{key}"),
    params:
        record=view_params,
    wildcard_constraints:
        stage="pack|relax",
        key="[0-9a-f]{12}",
    log:
        layout.view_log(BED_DIR, "{stage}", "{key}"),
    script:
        "../scripts/view.py"


use rule bed_view as run_view with:
    output:
        record=layout.view_file(RUN_DIR, "{stage}", "{key}"),
    wildcard_constraints:
        stage="shake|post",
        key="[0-9a-f]{12}",
    log:
        layout.view_log(RUN_DIR, "{stage}", "{key}"),
