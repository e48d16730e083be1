"""The typed API: the signatures cover the command line's flags, the stubs the native module,
the errors name their argument, and nothing is written without `out`."""

import ast
import inspect
import os
import pathlib
import pickle
import re
import subprocess
import sys
import tempfile

import pytest

import edhdp
import edhdp._edhdp
from edhdp import OptionError, OptionTypeError

ROOT = pathlib.Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "python" / "examples" / "typed.py"


def test_the_typed_example_runs():
    done = subprocess.run(
        [sys.executable, str(EXAMPLE)], check=True, capture_output=True, text=True
    )
    lines = done.stdout.splitlines()
    assert lines[1] == "bench: 2 runs, the first 10 events in 300 steps", lines
    assert [line.split(":")[1].strip() for line in lines[2:4]] == ["paper", "paper"]
    assert lines[4].startswith("evaluate: python:__main__.Regulator, 2 runs, ")
    assert lines[5] == "refused: seeds: OptionError"


def flags(edhdp_bin, command):
    """The long flags of `edhdp COMMAND --help`, spelt as keywords (`max_trials`)."""
    text = subprocess.run(
        [edhdp_bin, command, "--help"], check=True, capture_output=True, text=True
    ).stdout
    names = {m.replace("-", "_") for m in re.findall(r"^\s+(?:-\w, )?--([a-z0-9-]+)", text, re.M)}
    return names - {"help"}


def keywords(function):
    return {
        name
        for name, p in inspect.signature(function).parameters.items()
        if p.kind is not inspect.Parameter.VAR_KEYWORD
    }


def test_the_signatures_take_every_flag_of_the_command_line(edhdp_bin):
    bench = flags(edhdp_bin, "bench")
    assert keywords(edhdp.bench) == bench
    assert keywords(edhdp.sweep) == flags(edhdp_bin, "sweep")
    # evaluate: bench's but the learner's name, the trace and the threads, and sweep's shard;
    # its learner an object.
    assert keywords(edhdp.evaluate) == (bench - {"trace", "threads"}) | {"shard"}
    # The options the three share are typed alike, with the same defaults.
    signatures = [inspect.signature(f).parameters for f in (edhdp.bench, edhdp.sweep, edhdp.evaluate)]
    for name in keywords(edhdp.bench) & keywords(edhdp.sweep) - {"plant", "learner"}:
        kinds = {(str(s[name].annotation), repr(s[name].default)) for s in signatures if name in s}
        assert len(kinds) == 1, (name, kinds)


def test_the_fixed_defaults_are_the_librarys():
    got = edhdp.bench("linear", steps=20, threads=1)
    config = got["cells"][0]["config"]
    parameters = inspect.signature(edhdp.bench).parameters
    for name in ("seeds", "seed", "divergence_limit"):
        assert parameters[name].default == config[name], name
    assert got["cells"][0]["aggregate"]["runs"] == parameters["seeds"].default


def stub_names():
    """The stub's names: module level, and NativePlant's members (privates excluded)."""
    tree = ast.parse(pathlib.Path(edhdp._edhdp.__file__).with_name("_edhdp.pyi").read_text())
    top, members = set(), {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            top.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            top.add(node.target.id)
        if isinstance(node, ast.ClassDef):
            members[node.name] = {
                n.name for n in node.body if isinstance(n, ast.FunctionDef)
            } - {"__init__"}
    return {n for n in top if not n.startswith("_") or n == "__version__"}, members


def test_the_stub_lists_every_name_the_native_module_exports():
    top, members = stub_names()
    exported = {n for n in dir(edhdp._edhdp) if not n.startswith("_")} | {"__version__"}
    assert top == exported
    for cls, names in members.items():
        if cls.startswith("_"):
            continue
        native = getattr(edhdp._edhdp, cls)
        assert names == {n for n in dir(native) if not n.startswith("_")}, cls


def test_no_file_is_written_without_out(tmp_path, monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("a temporary file was asked for")

    for name in ("TemporaryDirectory", "NamedTemporaryFile", "mkstemp", "mkdtemp"):
        monkeypatch.setattr(tempfile, name, refuse)
    monkeypatch.setenv("TMPDIR", str(tmp_path))
    monkeypatch.chdir(tmp_path)
    got = edhdp.bench("linear", seeds=1, steps=50, threads=1)
    assert got["complete"] and got["cells"][0]["aggregate"]["runs"] == 1
    got = edhdp.sweep("linear", betas=[0, 0.01], seeds=1, steps=50, threads=1)
    assert len(got["cells"]) == 2
    # The native function itself returns the text without an `out`.
    text = edhdp._edhdp.run_sweep({"plant": "linear", "seeds": 1, "steps": 50, "threads": 1})
    assert text.startswith("{") and '"kind":"sweep"' in text
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    "call, error, argument, needle",
    [
        (lambda: edhdp.bench(seeds="ten"), OptionTypeError, "seeds", "expected a non-negative integer"),
        (lambda: edhdp.bench(seeds=True), OptionTypeError, "seeds", "got True"),
        (lambda: edhdp.bench(seeds=-1), OptionError, "seeds", "got -1"),
        (lambda: edhdp.bench(beta="0.1"), OptionTypeError, "beta", "expected a number"),
        (lambda: edhdp.bench(x0=3), OptionTypeError, "x0", "list of numbers"),
        (lambda: edhdp.bench(x0="1,a"), OptionError, "x0", "comma-separated list"),
        (lambda: edhdp.bench(x0=[0.1, 0.2, 0.3]), OptionError, "x0", "x0 must be 2 finite numbers"),
        (lambda: edhdp.bench(l_c=float("inf")), OptionError, "l_c", "l_c"),
        (lambda: edhdp.bench(redraw=(1, "a")), OptionTypeError, "redraw", "(failures, within)"),
        (lambda: edhdp.bench(redraw="6;5"), OptionError, "redraw", "is not F,W"),
        (lambda: edhdp.bench(plant_param="saturate"), OptionError, "plant_param", "NAME=VALUE"),
        (lambda: edhdp.bench(plant_param={"saturate": "no"}), OptionTypeError, "plant_param", "name: number"),
        (lambda: edhdp.bench(noise=["nope"]), OptionError, "noise", "noise"),
        (lambda: edhdp.bench("nope"), OptionError, "plant", "unknown plant 'nope'"),
        (lambda: edhdp.bench(beta=0.1, trigger="periodic:2"), OptionError, "trigger", "give one"),
        (lambda: edhdp.bench(threads=5000), OptionError, "threads", "at most"),
        (lambda: edhdp.bench(colour="red"), OptionError, "colour", "unexpected keyword argument 'colour'"),
        (lambda: edhdp.sweep("linear", resume=True), OptionError, "resume", "resume: needs out, the results file to resume"),
        (lambda: edhdp.sweep("linear", betas=[0, 0]), OptionError, "betas", "given twice"),
        (lambda: edhdp.sweep("linear", x0=[1.0]), OptionError, "x0", "linear, paper:0: x0 must be"),
        (lambda: edhdp.evaluate(object(), "linear"), OptionError, "learner", "act(x)"),
        (lambda: edhdp.evaluate(object(), "linear", nope=1), OptionError, "nope", "'nope'"),
        (lambda: edhdp.make(3), OptionTypeError, "name", "expected a plant name"),
    ],
)
def test_errors_are_typed_and_name_their_argument(call, error, argument, needle):
    with pytest.raises(error) as e:
        call()
    assert type(e.value) is error
    assert e.value.argument == argument
    assert needle in str(e.value) and "\n" not in str(e.value)
    assert isinstance(e.value, (edhdp.EdhdpError, ValueError))
    assert isinstance(e.value, TypeError) == (error is OptionTypeError)


def test_file_errors_name_the_file_argument(tmp_path):
    out = tmp_path / "b.json"
    edhdp.bench("linear", seeds=1, steps=20, out=out)
    with pytest.raises(OptionError, match="exists: pass force=True") as e:
        edhdp.bench("linear", seeds=1, steps=20, out=str(out))
    assert e.value.argument == "out"
    with pytest.raises(OptionError) as e:
        edhdp.bench("linear", seeds=1, steps=20, init=tmp_path / "missing.json")
    assert e.value.argument == "init"
    blocked = tmp_path / "a-file"
    blocked.write_text("")
    with pytest.raises(OSError):
        edhdp.bench("linear", seeds=1, steps=20, out=blocked / "b.json")


def test_option_errors_pickle_whole():
    with pytest.raises(OptionError) as e:
        edhdp.bench(seeds="ten")
    back = pickle.loads(pickle.dumps(e.value))
    assert type(back) is OptionTypeError and back.argument == "seeds"
    assert str(back) == str(e.value)
