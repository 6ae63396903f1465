"""The type stubs (.pyi) and the docstrings match the module.

Every public name of invjac and invjac._invjac is in the stubs and every
stub name in the module; each function's and method's parameters and
defaults are the ones pybind11 reports (its signature line) or Python's
inspect gives; every public class, function, method and property has a
docstring that says more than its signature.
"""
import ast
import dataclasses
import inspect
import re
from pathlib import Path

import pytest

import invjac
import invjac._invjac as compiled

PACKAGE = Path(invjac.__file__).parent


def stub(name):
    path = PACKAGE / name
    assert path.is_file(), f"{path} is missing"
    return ast.parse(path.read_text())


def split_top_level(text):
    parts, depth, cur = [], 0, ""
    for c in text:
        if c in "([{":
            depth += 1
        elif c in ")]}":
            depth -= 1
        if c == "," and depth == 0:
            parts.append(cur.strip())
            cur = ""
        else:
            cur += c
    if cur.strip():
        parts.append(cur.strip())
    return parts


def normalise(default):
    """A default's value when it is a literal (so 'a' == "a", 500.0 == 500.0), else its text."""
    try:
        return ast.literal_eval(default)
    except (ValueError, SyntaxError):
        return default


def pybind_parameters(obj, name):
    """[(name, default or None)] from pybind11's first docstring line `name(a: T = d, ...) -> R`."""
    doc = obj.__doc__ or ""
    first = doc.splitlines()[0] if doc else ""
    m = re.match(rf"{re.escape(name)}\((.*)\) -> ", first)
    assert m, f"{name}: no pybind11 signature line in {first!r}"
    out = []
    for p in split_top_level(m.group(1)):
        pname, _, rest = p.partition(":")
        default = rest.split(" = ", 1)[1] if " = " in rest else None
        out.append((pname.strip(), None if default is None else normalise(default)))
    return [p for p in out if p[0] != "self"]


def stub_parameters(fn):
    args = fn.args
    positional = args.posonlyargs + args.args
    defaults = [None] * (len(positional) - len(args.defaults)) + [normalise(ast.unparse(d)) for d in args.defaults]
    return [(a.arg, d) for a, d in zip(positional, defaults) if a.arg != "self"]


def members(node):
    """{name: ast node} of a module or class body (functions, classes, annotated names, imports' aliases)."""
    out = {}
    for n in node.body:
        if isinstance(n, (ast.FunctionDef, ast.ClassDef)):
            out[n.name] = n
        elif isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name):
            out[n.target.id] = n
        elif isinstance(n, ast.Assign):
            for t in n.targets:
                if isinstance(t, ast.Name):
                    out[t.id] = n
        elif isinstance(n, ast.ImportFrom):
            for a in n.names:
                out[a.asname or a.name] = n
    return out


def public(names):
    return {n for n in names if not n.startswith("__") or n == "__version__"}


CLASS_DUNDERS = {"__init__", "__iter__", "__next__", "__len__"}


def class_members(cls):
    names = set()
    for n, v in vars(cls).items():
        if n.startswith("_") and n not in CLASS_DUNDERS:
            continue
        if n == "__init__" and not (getattr(v, "__doc__", "") or "").startswith("__init__("):
            continue  # pybind11's placeholder for a class without a constructor
        names.add(n)
    return names


def test_the_compiled_module_and_its_stub_have_the_same_names():
    stubbed = members(stub("_invjac.pyi"))
    module = {n for n in dir(compiled) if not n.startswith("__")} | {"__version__"}
    aliases = {"ArrayLike", "FloatArray", "ImageArray", "CameraArg", "Any", "Callable", "Dict", "Iterator", "List",
               "Optional", "Sequence", "Tuple", "Union", "np", "npt"}
    assert module - set(stubbed) == set(), "in the module, not in _invjac.pyi"
    assert set(stubbed) - module - aliases == set(), "in _invjac.pyi, not in the module"


@pytest.mark.parametrize("name", sorted(n for n in dir(compiled) if inspect.isclass(getattr(compiled, n))))
def test_each_compiled_class_matches_its_stub(name):
    cls = getattr(compiled, name)
    node = members(stub("_invjac.pyi"))[name]
    stubbed = members(node)
    assert class_members(cls) == set(stubbed), name
    for member, n in stubbed.items():
        value = vars(cls)[member]
        if isinstance(n, ast.FunctionDef) and not any(
                isinstance(d, ast.Name) and d.id == "property" for d in n.decorator_list):
            fn = getattr(cls, member)
            assert stub_parameters(n) == pybind_parameters(fn, member), f"{name}.{member}"
        else:  # a property: read-only in the stub exactly when it has no setter
            assert isinstance(value, property), f"{name}.{member}"
            read_only = isinstance(n, ast.FunctionDef)
            assert read_only == (value.fset is None), f"{name}.{member}: read-only is {value.fset is None}"


def test_each_compiled_function_matches_its_stub():
    stubbed = members(stub("_invjac.pyi"))
    functions = [n for n in dir(compiled) if not n.startswith("__") and callable(getattr(compiled, n))
                 and not inspect.isclass(getattr(compiled, n))]
    assert len(functions) >= 10
    for name in functions:
        assert stub_parameters(stubbed[name]) == pybind_parameters(getattr(compiled, name), name), name


def test_the_package_stub_matches_the_package():
    stubbed = members(stub("__init__.pyi"))
    assert set(invjac.__all__) <= set(stubbed), set(invjac.__all__) - set(stubbed)
    for name in ("learn_inverse_jacobian", "run_servo"):
        sig = inspect.signature(getattr(invjac, name))
        expected = [(p.name, None if p.default is p.empty else p.default) for p in sig.parameters.values()]
        assert stub_parameters(stubbed[name]) == expected, name
    for name in ("LearnResult", "ServoResult"):
        fields = [f.name for f in dataclasses.fields(getattr(invjac, name))]
        annotated = [n.target.id for n in stubbed[name].body if isinstance(n, ast.AnnAssign)]
        assert annotated == fields, name
    assert (PACKAGE / "py.typed").is_file()


def described(obj, name):
    """The docstring without pybind11's signature lines."""
    lines = [l for l in (obj.__doc__ or "").splitlines()
             if not re.match(rf"^({re.escape(name)})?\(.*\) -> ", l) and l.strip()]
    return " ".join(lines).strip()


def test_every_public_class_function_method_and_property_has_a_docstring():
    missing = []
    for name in invjac.__all__:
        obj = getattr(invjac, name)
        if not described(obj, name):
            missing.append(name)
        if inspect.isclass(obj):
            for member, value in vars(obj).items():
                if member.startswith("_") and member not in ("__init__", "__len__", "__next__", "__iter__"):
                    continue
                if dataclasses.is_dataclass(obj) and member in {f.name for f in dataclasses.fields(obj)}:
                    continue  # a dataclass field: described by its class's docstring
                if member == "__init__" and not (value.__doc__ or "").startswith("__init__("):
                    continue
                target = value.fget if isinstance(value, property) and not value.__doc__ else value
                if isinstance(value, staticmethod):
                    target = getattr(obj, member)
                if not described(target, member):
                    missing.append(f"{name}.{member}")
    assert missing == [], f"no docstring: {missing}"


def test_help_shows_arguments_units_and_defaults():
    text = invjac.Tracker.__init__.__doc__
    assert "points: int = 400" in text and "min_correlation: float = 0.75" in text
    assert "metres" in text and "pixels" in text
