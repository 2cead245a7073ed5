"""The API reference's pages, generated from ``fjmodel.__all__`` (``docs/conf.py`` calls
``write_api_pages`` at every build; ``tests/test_docstrings.py`` checks every public name
has its entry)."""

from __future__ import annotations

import inspect
from pathlib import Path

import fjmodel


def laws_page() -> str:
    """``api/laws.md``: every registered law and its settings, from their declarations
    (``fjmodel.control.settings.setting``: the same table ``fjm laws`` prints), then a
    robot's laws."""
    from fjmodel.cli.laws import listed_laws, settings_table
    out = ["# The laws and their settings", "",
           "Each law's settings as its settings class declares them (`fjm laws` prints the "
           "same): the name is the keyword, the settings file's key, `fjm simulate --set "
           "NAME=VALUE`, the C index `FJ_<LAW>_G_<NAME>` and the FMU's parameter. A robot's "
           "laws (`joint:msac`, ...) take per-joint gains a rule gives (`joint_gains`, "
           "`task_gains`): their default is *given*.", ""]
    for name, title, law in listed_laws(None):
        cls = getattr(law, "settings_type", law)
        out += [f"## `{name}`: {title}", "",
                f"Settings class: `{cls.__name__}`.", "",
                "| name | symbol | range | default | meaning |", "|---|---|---|---|---|"]
        out += [f"| `{r['name']}` | {r['symbol']} | {r['range']} | {r['default']} | "
                f"{r['doc']} |" for r in settings_table(law)]
        out.append("")
    return "\n".join(out) + "\n"


def write_api_pages(api: Path) -> list[Path]:
    """``api/<wing>.md``: every public name of ``fjmodel`` by the wing that defines it
    (``fjmodel._LAZY``), then ``files`` and ``testing``, and ``api/index.md``; the pages
    written."""
    titles = {"core": "Models and robots (fjmodel.core)",
              "control": "Laws and analysis (fjmodel.control)",
              "sim": "Simulation, trajectories and sweeps (fjmodel.sim)",
              "study": "The paper's study (fjmodel.study)"}
    wings: dict[str, list[str]] = {}
    for name in fjmodel.__all__:
        wings.setdefault(fjmodel._LAZY[name].lstrip(".").split(".")[0], []).append(name)
    api = Path(api)
    api.mkdir(parents=True, exist_ok=True)
    pages = []
    for wing, names in wings.items():
        lines = [f"# {titles[wing]}", "", "```{eval-rst}", ".. currentmodule:: fjmodel", ""]
        for name in names:
            obj = getattr(fjmodel, name)
            if inspect.isclass(obj):
                lines.append(f".. autoclass:: {name}")
            elif callable(obj):
                lines.append(f".. autofunction:: {name}")
            else:
                lines.append(f".. autodata:: {name}\n   :annotation:")
            lines.append("")
        lines.append("```")
        (api / f"{wing}.md").write_text("\n".join(lines) + "\n")
        pages.append(wing)
    for module, title in (("files", "Files written atomically (fjmodel.files)"),
                          ("testing", "Testing helpers (fjmodel.testing)")):
        (api / f"{module}.md").write_text(
            f"# {title}\n\n```{{eval-rst}}\n.. automodule:: fjmodel.{module}\n"
            "   :members:\n```\n")
        pages.append(module)
    (api / "laws.md").write_text(laws_page())
    pages.append("laws")
    (api / "index.md").write_text(
        "# API reference\n\nEvery public name of `fjmodel`, by the wing that defines it "
        "(a lower wing never imports a higher one).\n\n```{toctree}\n:maxdepth: 1\n\n"
        + "\n".join(pages) + "\n```\n")
    return sorted(api.glob("*.md"))
