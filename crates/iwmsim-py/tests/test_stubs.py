"""The type stubs (`iwmsim/__init__.pyi`) say what the package does: every public function and
method of the runtime module has a stub with the same parameters, in the same order, of the same
kinds (positional, keyword-only, *args), with a default where the runtime has one; and mypy's
view of the examples agrees (`.ci/run` runs mypy over them)."""

import ast
import inspect
import pathlib

import iwmsim

STUB = pathlib.Path(iwmsim.__file__).with_name("__init__.pyi")


def _stub_params(fn: ast.FunctionDef) -> list:
    a = fn.args
    out = []
    positional = a.posonlyargs + a.args
    first_default = len(positional) - len(a.defaults)
    for k, p in enumerate(positional):
        out.append((p.arg, "POSITIONAL_OR_KEYWORD", k >= first_default))
    if a.vararg:
        out.append((a.vararg.arg, "VAR_POSITIONAL", False))
    for p, d in zip(a.kwonlyargs, a.kw_defaults):
        out.append((p.arg, "KEYWORD_ONLY", d is not None))
    if a.kwarg:
        out.append((a.kwarg.arg, "VAR_KEYWORD", False))
    return out


def _runtime_params(fn) -> list:
    sig = inspect.signature(fn)
    return [(p.name, p.kind.name, p.default is not inspect.Parameter.empty) for p in sig.parameters.values()]


def _stubs() -> dict:
    tree = ast.parse(STUB.read_text())
    found = {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            found[node.name] = node
        elif isinstance(node, ast.ClassDef):
            for item in node.body:
                if isinstance(item, ast.FunctionDef) and not any(
                    isinstance(d, ast.Attribute) and d.attr == "setter" for d in item.decorator_list
                ):
                    found.setdefault(f"{node.name}.{item.name}", item)
    return found


def test_every_public_function_has_a_stub_with_its_parameters():
    stubs = _stubs()
    runtime = {}
    for name, obj in vars(iwmsim).items():
        if name.startswith("_"):
            continue
        if inspect.isfunction(obj) and obj.__module__ == "iwmsim":
            runtime[name] = obj
        elif inspect.isclass(obj) and obj.__module__ == "iwmsim":
            for m, f in vars(obj).items():
                if inspect.isfunction(f) and (not m.startswith("_") or m == "__init__"):
                    runtime[f"{name}.{m}"] = f
    problems = []
    for key, f in runtime.items():
        if key not in stubs:
            problems.append(f"iwmsim.{key} has no stub")
        elif _stub_params(stubs[key]) != _runtime_params(f):
            problems.append(f"iwmsim.{key}: stub {_stub_params(stubs[key])} != runtime {_runtime_params(f)}")
    assert problems == []
    assert len(runtime) >= 20, len(runtime)
