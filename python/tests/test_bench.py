"""`edhdp.bench` and `edhdp.sweep`: the results the command line writes, as Python dicts."""

import json
import subprocess

import pytest

import edhdp


def strip_timings(doc):
    """A results document without what depends on the machine and the moment."""
    doc = json.loads(json.dumps(doc))
    doc.pop("meta")
    for cell in doc["cells"]:
        cell.pop("timing", None)
        for run in cell["runs"]:
            run.pop("timing", None)
            run.get("metrics", {}).pop("wall_seconds", None)
    return doc


def test_bench_returns_the_file_the_command_line_writes(edhdp_bin, tmp_path):
    options = {"beta": 0.01, "seeds": 2, "steps": 300, "threads": 1}
    got = edhdp.bench("linear", **options)
    assert got["kind"] == "bench" and got["complete"] is True
    [cell] = got["cells"]
    assert cell["config"]["plant"] == "linear" and cell["aggregate"]["runs"] == 2
    out = tmp_path / "bench.json"
    subprocess.run(
        [edhdp_bin, "bench", "--plant", "linear", "--beta", "0.01", "--seeds", "2",
         "--steps", "300", "--threads", "1", "--out", str(out)],
        check=True,
        capture_output=True,
    )
    assert strip_timings(got) == strip_timings(json.loads(out.read_text()))


def test_bench_writes_out_when_asked(tmp_path):
    out = tmp_path / "b.json"
    got = edhdp.bench("pendulum-analytic", seeds=1, steps=100, max_trials=2, out=out)
    assert json.loads(out.read_text())["cells"] == got["cells"]
    with pytest.raises(ValueError, match="exists"):
        edhdp.bench("pendulum-analytic", seeds=1, steps=100, out=out)
    edhdp.bench("pendulum-analytic", seeds=1, steps=100, out=out, force=True)


def test_sweep_returns_one_cell_per_plant_and_trigger():
    got = edhdp.sweep(
        ["linear", "cartpole-analytic"], betas=[0, 0.01], seeds=2, steps=200, max_trials=2
    )
    assert got["kind"] == "sweep"
    cells = [(c["config"]["plant"], c["config"]["trigger"]) for c in got["cells"]]
    assert len(cells) == 4 and {p for p, _ in cells} == {"linear", "cartpole-analytic"}
    got = edhdp.sweep("linear", triggers="periodic:2,4", seeds=1, steps=100)
    assert len(got["cells"]) == 2


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: edhdp.bench("nope"), "plant: unknown plant 'nope'"),
        (lambda: edhdp.bench("linear", beta=-1.0), "beta"),
        (lambda: edhdp.bench("linear", colour="red"), "unexpected keyword argument 'colour'"),
        (lambda: edhdp.bench("linear", l_c=math_inf()), "l_c"),
        (lambda: edhdp.sweep("linear,linear"), "given twice"),
        # Legal but extreme: refused by the configuration's check, never a PanicException.
        (lambda: edhdp.bench("linear", init_range=1e308), "init_range"),
        (lambda: edhdp.bench("cartpole", seeds=1, steps=20, redraw=(2**64 - 1, 1)), "redraw"),
    ],
)
def test_bad_arguments_raise_value_error_with_one_line(call, message):
    with pytest.raises(ValueError, match=message) as e:
        call()
    assert "\n" not in str(e.value)


def math_inf():
    return float("inf")
