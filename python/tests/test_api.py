"""The public API: a stub and a docstring for every public name, and the docs' examples run."""

import ast
import pathlib
import re

import pytest

import rover_mdo
from conftest import ROOT

PKG = pathlib.Path(rover_mdo.__file__).parent


def stub_names(path):
    tree = ast.parse(path.read_text())
    names = {}
    for node in tree.body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            names[node.name] = {
                n.name for n in node.body if isinstance(n, ast.FunctionDef)
            } | {n.target.id for n in node.body if isinstance(n, ast.AnnAssign) and isinstance(n.target, ast.Name)}
        elif isinstance(node, ast.AnnAssign):
            names[node.target.id] = set()
    return names


def test_every_public_name_of_the_extension_has_a_stub_and_a_docstring():
    from rover_mdo import _core

    stubs = stub_names(PKG / "_core.pyi")
    public = [n for n in dir(_core) if not n.startswith("_") or n == "__version__"]
    for name in public:
        obj = getattr(_core, name)
        if isinstance(obj, type(_core)):
            continue  # the benchmark helpers' submodule
        assert name in stubs, f"_core.pyi lacks {name}"
        if name != "__version__":
            assert obj.__doc__ and len(obj.__doc__.strip()) > 20, f"{name} has no docstring"
        if isinstance(obj, type) and not issubclass(obj, BaseException):
            members = [m for m in vars(obj) if not m.startswith("_")]
            for m in members:
                assert m in stubs[name], f"_core.pyi lacks {name}.{m}"
                doc = getattr(obj, m).__doc__
                assert doc and doc.strip(), f"{name}.{m} has no docstring"


def test_every_name_of_the_package_has_a_stub():
    init = stub_names(PKG / "__init__.pyi")
    text = (PKG / "__init__.pyi").read_text()
    for name in rover_mdo.__all__:
        assert name in init or re.search(rf"\b{name} as {name}\b", text), name
    for mod in ("pymoo", "distributed"):
        stubs = stub_names(PKG / f"{mod}.pyi")
        m = __import__(f"rover_mdo.{mod}", fromlist=["x"])
        for name in m.__all__:
            assert name in stubs, f"{mod}.pyi lacks {name}"
            assert getattr(m, name).__doc__, f"{mod}.{name} has no docstring"


def python_blocks(path):
    return re.findall(r"```python\n(.*?)```", path.read_text(), flags=re.S)


@pytest.mark.parametrize("doc", ["README.md", "docs/python.md"])
def test_the_docs_python_examples_run(doc, tmp_path, monkeypatch):
    blocks = python_blocks(ROOT / doc)
    assert blocks, f"{doc} has no python example"
    monkeypatch.chdir(tmp_path)
    for code in blocks:
        if "SLURMCluster" in code or "tcp://" in code:
            continue  # needs a queue or a scheduler that CI does not have
        if "LocalCluster(" in code:
            continue  # test_distributed.py runs this path on its own 2-worker LocalCluster
        exec(compile(code, f"{doc} example", "exec"), {"__name__": "__main__"})


def extras():
    """The optional dependencies of python/pyproject.toml: extra name -> package names."""
    text = (ROOT / "python" / "pyproject.toml").read_text()
    section = text.split("[project.optional-dependencies]", 1)[1].split("\n[", 1)[0]
    out = {}
    for name, deps in re.findall(r"^(\w[\w-]*)\s*=\s*\[(.*)\]\s*$", section, flags=re.M):
        out[name] = {re.split(r"[<>=\[ ]", d.strip().strip('"'))[0] for d in deps.split(",") if d.strip()}
    return out


@pytest.mark.parametrize("doc", ["README.md", "docs/python.md", "python/README.md"])
def test_the_docs_install_what_their_examples_import_without_a_second_rust_build(doc):
    text = (ROOT / doc).read_text()
    installs = re.findall(r"^.*pip install [^\n]*\./python[^\n]*$", text, flags=re.M)
    assert installs, f"{doc} has no install line"
    # pip builds in python/target unless told to reuse the workspace's target directory.
    for line in installs:
        assert 'CARGO_TARGET_DIR="$PWD/target"' in line, line
    named = set()
    for line in installs:
        for group in re.findall(r"\./python\[([\w,-]+)\]", line):
            named |= set(group.split(","))
    known = extras()
    assert named <= set(known), named - set(known)
    provided = set().union(set(), *(known[n] for n in named)) | {"numpy"}
    # A package the text tells to install on its own (`pip install dask-jobqueue`).
    provided |= {p.replace("-", "_") for p in re.findall(r"pip install ([A-Za-z][\w-]*)", text)}
    imported = set()
    for code in python_blocks(ROOT / doc):
        imported |= set(re.findall(r"^\s*import (\w+)", code, flags=re.M))
        imported |= set(re.findall(r"^\s*from (\w+)", code, flags=re.M))
    third_party = imported - {"rover_mdo", "json", "math", "pathlib", "os", "sys", "csv"}
    assert third_party <= provided, f"{doc} imports {third_party - provided}, which no install line provides"
