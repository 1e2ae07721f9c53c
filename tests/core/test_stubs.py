"""The hand-written stubs (python/astro_core/__init__.pyi) match the native module."""

import ast
import inspect
import pathlib

import astro_core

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
