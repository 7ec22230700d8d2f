"""The type stubs (sinew/_sinew.pyi) describe the compiled module: every class, method,
property and function in one is in the other, so editors complete what exists."""

from __future__ import annotations

import ast
import inspect
from pathlib import Path

import sinew
from sinew import _sinew

STUB = Path(sinew.__file__).with_name("_sinew.pyi")


def stub_members() -> dict[str, set[str]]:
    tree = ast.parse(STUB.read_text(encoding="utf-8"))
    out: dict[str, set[str]] = {"": set()}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            out[node.name] = {
                n.name for n in node.body if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))
            }
        elif isinstance(node, ast.FunctionDef):
            out[""].add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            out[""].add(node.target.id)
    return out


def public(names) -> set[str]:
    return {n for n in names if not n.startswith("_") or n in ("__init__",)}


def test_the_stub_file_is_shipped_with_the_package() -> None:
    assert STUB.is_file()
    assert STUB.with_name("py.typed").is_file()


def test_every_class_and_function_of_the_module_is_in_the_stub_and_back() -> None:
    stubs = stub_members()
    module_classes = {n for n, v in vars(_sinew).items() if inspect.isclass(v)}
    stub_classes = set(stubs) - {""}
    assert module_classes == stub_classes
    module_values = {
        n for n, v in vars(_sinew).items() if not inspect.isclass(v) and not inspect.ismodule(v)
    }
    module_values = {n for n in module_values if not n.startswith("__") or n == "__version__"}
    # Module-level names in the stub that are not values: type aliases.
    aliases = {"Array", "FingerKey", "LawName", "ModeName", "MethodName"}
    assert module_values == (stubs[""] - aliases)


def test_every_member_of_every_class_is_in_the_stub_and_back() -> None:
    stubs = stub_members()
    for name, members in stubs.items():
        if not name:
            continue
        cls = getattr(_sinew, name)
        real = public(n for n in dir(cls) if n in vars(cls))
        real.discard("__init__")
        stubbed = public(members)
        stubbed.discard("__init__")
        # Dunder protocol methods are listed in the stub where the class supports them.
        dunders = {m for m in members if m.startswith("__") and m != "__init__"}
        assert real == stubbed | (real & dunders) and dunders <= set(dir(cls)), name


def test_every_public_name_has_a_docstring() -> None:
    for name in sinew.__all__:
        obj = getattr(sinew, name)
        if inspect.isclass(obj) or inspect.isfunction(obj) or inspect.isbuiltin(obj):
            assert (obj.__doc__ or "").strip(), name
