"""Every public function and class documents its parameters in a numpydoc section
(python-control's docstring test is the model): the names of ``fjmodel.__all__`` and of
``fjmodel.files`` and ``fjmodel.testing``, and their classes' public methods. A parameter
of the signature missing from the section is named with its function."""

import enum
import inspect
import re

import pytest

import fjmodel as fj
import fjmodel.files
import fjmodel.testing

PUBLIC = [(name, getattr(fj, name)) for name in fj.__all__] + \
    [(f"files.{n}", getattr(fjmodel.files, n)) for n in fjmodel.files.__all__] + \
    [(f"testing.{n}", getattr(fjmodel.testing, n)) for n in fjmodel.testing.__all__]


def _callables():
    for name, obj in PUBLIC:
        if inspect.isclass(obj):
            if issubclass(obj, enum.Enum):
                continue
            yield name, obj, True
            for attr, member in vars(obj).items():
                if attr.startswith("_"):
                    continue
                if isinstance(member, (staticmethod, classmethod)):
                    member = member.__func__
                if inspect.isfunction(member):
                    yield f"{name}.{attr}", member, False
        elif callable(obj):
            yield name, obj, False


def _parameters(obj) -> list[str]:
    try:
        sig = inspect.signature(obj)
    except (TypeError, ValueError):
        return []
    out = []
    for p in sig.parameters.values():
        if p.name in ("self", "cls") or p.name.startswith("_"):
            continue
        out.append(("**" if p.kind is p.VAR_KEYWORD else "*" if p.kind is p.VAR_POSITIONAL
                    else "") + p.name)
    return out


def _documented(doc: str, section: str) -> set[str]:
    """The names a numpydoc section lists (``a, b : type`` counts both)."""
    m = re.search(rf"^{section}\n-+\n(.*?)(?:\n\S[^\n]*\n-+\n|\Z)", doc, re.S | re.M)
    if not m:
        return set()
    names = set()
    for line in m.group(1).splitlines():
        if line and not line.startswith(" ") and (":" in line or line.strip().isidentifier()
                                                   or line.startswith("*")):
            names |= {n.strip() for n in line.split(":")[0].split(",")}
    return names


CASES = list(_callables())


@pytest.mark.parametrize("name, obj, is_class", CASES, ids=[c[0] for c in CASES])
def test_every_parameter_is_documented(name, obj, is_class):
    params = _parameters(obj)
    if not params:
        return
    doc = inspect.getdoc(obj) or ""
    listed = _documented(doc, "Parameters") | (_documented(doc, "Attributes") if is_class
                                               else set())
    assert listed, f"{name}: no Parameters section"
    missing = [p for p in params if p not in listed and p.lstrip("*") not in listed]
    assert not missing, f"{name}: {', '.join(missing)} not in its Parameters section"


def test_the_check_can_fail():
    def undocumented(a, b):
        """Adds.

        Parameters
        ----------
        a : int
            One.
        """
    assert _documented(inspect.getdoc(undocumented), "Parameters") == {"a"}
    assert "b" not in _documented(inspect.getdoc(undocumented), "Parameters")


def test_the_api_reference_has_every_public_name(tmp_path):
    """docs/api_pages.py (what make docs renders): every name of ``fjmodel.__all__`` has
    its autodoc entry on its wing's page, and the index lists every page."""
    import importlib.util
    from pathlib import Path
    path = Path(__file__).resolve().parents[1] / "docs" / "api_pages.py"
    spec = importlib.util.spec_from_file_location("api_pages", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    pages = module.write_api_pages(tmp_path)
    text = "\n".join(p.read_text() for p in pages)
    for name in fj.__all__:
        assert re.search(rf"^\.\. auto(class|function|data):: {name}$", text, re.M), name
    index = (tmp_path / "index.md").read_text()
    assert all(p.stem in index for p in pages if p.stem != "index")
