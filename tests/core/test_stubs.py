"""The hand-written stubs (python/astro_core/__init__.pyi) match the native module."""

import ast
import inspect
import pathlib
import re

import astro_core
import numpy as np
import pytest

PYI = pathlib.Path(astro_core.__file__).with_name("__init__.pyi")


def controller_section():
    text = PYI.read_text()
    start = text.index("BEGIN controller section")
    end = text.index("END controller section")
    return ast.parse(text[text.index("\n", start) : text.rindex("\n", 0, end)])


def test_every_stubbed_name_exists_with_its_members():
    # GIVEN the controller section of the stubs WHEN compared with the module
    tree = controller_section()
    names = 0
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            assert callable(getattr(astro_core, node.name)), node.name
            names += 1
        elif isinstance(node, ast.ClassDef):
            cls = getattr(astro_core, node.name)
            for item in node.body:
                if isinstance(item, ast.FunctionDef):
                    # THEN every stubbed method and property is really there
                    assert hasattr(cls, item.name), f"{node.name}.{item.name}"
            names += 1
    assert names == 6


def test_every_public_runtime_name_is_stubbed():
    tree = controller_section()
    stubbed = {n.name for n in tree.body if isinstance(n, ast.FunctionDef | ast.ClassDef)}
    public = {n for n in dir(astro_core) if not n.startswith("_") and (inspect.isclass(getattr(astro_core, n)) or callable(getattr(astro_core, n)))}
    ours = {"Controller", "Output", "ControllerBank", "step", "step_batch", "step_bank"}
    assert ours <= public
    assert ours == stubbed


def test_stubbed_parameters_match_runtime_signatures():
    tree = controller_section()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            sig = inspect.signature(getattr(astro_core, node.name))
            stub = [a.arg for a in node.args.args]
            assert list(sig.parameters) == stub, node.name


# --- the whole stub file (both sections) against the runtime, as mypy.stubtest checks it ---

def whole_stub():
    return ast.parse(PYI.read_text())


def stubbed_classes():
    """(stub ClassDef, runtime class) for every public class of the stubs."""
    return [(n, getattr(astro_core, n.name)) for n in whole_stub().body
            if isinstance(n, ast.ClassDef) and not n.name.startswith("_")]


def test_given_a_class_that_cannot_be_subclassed_then_the_stub_marks_it_final():
    classes = stubbed_classes()
    assert {n.name for n, _ in classes} >= {"Controller", "ControllerBank", "Output", "Plant", "PlantReading", "PlantTruth"}
    for node, cls in classes:
        # GIVEN a runtime class WHEN subclassed
        try:
            type("Sub", (cls,), {})
            subclassable = True
        except TypeError:
            subclassable = False
        # THEN the stub says @final exactly when Python refuses ("not an acceptable base type")
        final = any(ast.unparse(d) in ("final", "typing.final") for d in node.decorator_list)
        assert final == (not subclassable), node.name


def _shape(params):
    """(kind, name) of each parameter after self/cls; a positional-only one by kind alone."""
    return [(p.kind, None if p.kind is inspect.Parameter.POSITIONAL_ONLY else p.name) for p in params]


def _stub_signature(fn: ast.FunctionDef):
    a = fn.args
    P = inspect.Parameter
    params = [P(x.arg, P.POSITIONAL_ONLY) for x in a.posonlyargs] + [P(x.arg, P.POSITIONAL_OR_KEYWORD) for x in a.args]
    params += [P(x.arg, P.KEYWORD_ONLY) for x in a.kwonlyargs]
    return params[1:]  # self / cls


def test_given_stubbed_methods_then_their_parameters_are_the_runtime_ones_where_they_live():
    compared = 0
    for node, cls in stubbed_classes():
        methods = [f for f in node.body if isinstance(f, ast.FunctionDef)
                   and not any(ast.unparse(d) in ("property", "staticmethod") for d in f.decorator_list)]
        for fn in methods:
            # GIVEN a stubbed method WHEN its runtime signature is read (a constructor's from
            # the class: pyo3 puts its parameters on __new__, and __init__ is object's)
            if fn.name == "__init__":
                assert cls.__init__ is not object.__init__, f"{node.name}: constructor parameters belong on __new__"
            if fn.name == "__new__":
                runtime = list(inspect.signature(cls).parameters.values())
            else:
                try:
                    runtime = list(inspect.signature(getattr(cls, fn.name)).parameters.values())[1:]
                except ValueError:  # no text signature at runtime (a pyo3 slot): nothing to compare
                    continue
            # THEN names, order and kinds (positional-only included) agree
            assert _shape(_stub_signature(fn)) == _shape(runtime), f"{node.name}.{fn.name}"
            compared += 1
    assert compared >= 30


def _aliases():
    """The stub's module-level `Name = annotation` assignments, as source text."""
    return {n.targets[0].id: ast.unparse(n.value) for n in whole_stub().body
            if isinstance(n, ast.Assign) and isinstance(n.targets[0], ast.Name)}


def _expanded(annotation: str, aliases: dict) -> str:
    """``annotation`` with every alias (whole words) replaced by its text, to the bottom."""
    word = re.compile(r"\b(" + "|".join(map(re.escape, aliases)) + r")\b")
    for _ in range(5):  # aliases of aliases
        annotation = word.sub(lambda m: aliases[m[1]], annotation)
    return annotation


def _annotation(owner: str | None, fn: str, param: str) -> str:
    body = whole_stub().body
    if owner is not None:
        body = next(n for n in body if isinstance(n, ast.ClassDef) and n.name == owner).body
    f = next(n for n in body if isinstance(n, ast.FunctionDef) and n.name == fn)
    arg = next(a for a in f.args.args if a.arg == param)
    return _expanded(ast.unparse(arg.annotation), _aliases())


# (owner, method, parameter, a call the runtime takes with a numpy value there)
NUMPY_ARGS = [
    ("Controller", "step", "gauges", lambda: astro_core.Controller().step(np.asarray([2048] * 4), np.asarray([2048] * 3))),
    ("Controller", "step", "gyros", lambda: astro_core.Controller().step([2048] * 4, np.full(3, 2048.0))),
    ("Controller", "step", "thc", lambda: astro_core.Controller().step([2048] * 4, [2048] * 3, thc=np.full(3, 128))),
    ("Controller", "set_gains", "p", lambda: astro_core.Controller().set_gains(p=np.array([1, 2, 3]))),
    ("ControllerBank", "set_gains", "i", lambda: astro_core.ControllerBank(1).set_gains(i=np.array([1, 2]))),
    (None, "step", "gauges", lambda: astro_core.step(astro_core.Controller(), np.zeros(4, int), [2048] * 3)),
    ("Plant", "step", "motors", lambda: astro_core.Plant().step(np.zeros(8, dtype=np.int64), 0.4)),
    ("Plant", "advance", "motors", lambda: astro_core.Plant().advance(np.zeros(8), 0.4)),
    ("Plant", "push", "force", lambda: astro_core.Plant().push(0, 1, force=np.array([1.0, 0, 0]))),
    ("Plant", "push", "torque", lambda: astro_core.Plant().push(0, 1, torque=np.array([1.0, 0, 0]))),
    ("Plant", "set_velocity", "omega", lambda: astro_core.Plant().set_velocity(omega=np.zeros(3))),
    ("Plant", "hold", "position", lambda: astro_core.Plant().hold(0, 1, position=np.zeros(3))),
    ("Plant", "jet", "direction", lambda: astro_core.Plant().jet(np.zeros(3), np.array([1.0, 0, 0]), 1.0)),
]


@pytest.mark.parametrize("owner, fn, param, call", NUMPY_ARGS, ids=[f"{o}.{f}.{p}" for o, f, p, _ in NUMPY_ARGS])
def test_given_an_ndarray_the_runtime_takes_then_the_stub_admits_one(owner, fn, param, call):
    # GIVEN a 1-D numpy array the runtime accepts for the parameter
    call()
    # WHEN the stub's annotation is read (its aliases expanded) THEN it admits an ndarray
    # of numbers, not only a Sequence (an ndarray is none)
    assert "npt.NDArray[np.integer[Any] | np.floating[Any]]" in _annotation(owner, fn, param)


def test_given_whole_floats_and_numpy_scalars_the_runtime_takes_then_the_stub_admits_them():
    # GIVEN levels and integers as docs/plant.md and docs/controller.md give them
    astro_core.Plant().step([0.0] * 8, np.float32(0.4))
    astro_core.Controller().set_panel(np.float32(236))
    astro_core.Plant(seed=np.uint64(1))
    # WHEN the annotations are read THEN a whole float, a numpy integer and a numpy float fit
    motors = _annotation("Plant", "step", "motors")
    assert "Sequence[int | float | SupportsIndex | np.floating[Any]]" in motors
    assert "SupportsFloat" in _annotation("Plant", "step", "dt")
    assert "np.floating[Any]" in _annotation("Controller", "set_panel", "panel")
    assert "SupportsIndex" in _annotation("Plant", "__new__", "seed")
