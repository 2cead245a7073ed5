"""Sphinx configuration of fjmodel's documentation site (``make docs`` builds it into
docs/_build/html with warnings as errors).

* Pages are Markdown (MyST); the tutorials are executed notebooks in MyST text
  (``myst_nb``): their outputs are what the code printed at build time, and a cell that
  raises breaks the build.
* The gallery is ``examples/`` executed by sphinx-gallery: each example's code, its text
  and the figures it writes (the scraper below picks up the PNGs an example saves into
  the output folder it is given); an example that fails breaks the build.
* The API reference (``api/``) is generated here from ``fjmodel.__all__`` grouped by wing
  (``fjmodel._LAZY`` says which module defines each name), numpydoc sections by napoleon.
* The docstrings' examples run as doctests in their modules (``make docs`` runs pytest's
  ``--doctest-modules`` after the build; ``make test`` runs them too).
"""

from __future__ import annotations

import atexit
import os
import shutil
import sys
import tempfile
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(HERE))

import fjmodel  # noqa: E402

project = "fjmodel"
author = "the fjmodel developers"
copyright = "2026, the fjmodel developers"
release = version = fjmodel.__version__

extensions = ["sphinx.ext.autodoc", "sphinx.ext.napoleon", "myst_nb",
              "sphinx_gallery.gen_gallery"]
exclude_patterns = ["_build", "**.ipynb_checkpoints", "jupyter_execute",
                    "auto_examples/*.ipynb", "auto_examples/*/*.ipynb"]
html_theme = "furo"
html_title = f"fjmodel {release}"
myst_enable_extensions = ["dollarmath", "colon_fence"]
myst_heading_anchors = 3
suppress_warnings = ["config.cache"]          # the gallery's scraper is a function

# the tutorials: executed at every build; a cell that raises breaks it
nb_execution_mode = "force"
nb_execution_timeout = 600
nb_execution_raise_on_error = True
nb_execution_show_tb = True
nb_merge_streams = True

# numpydoc sections (Parameters, Returns, Raises, Examples) through napoleon
napoleon_google_docstring = False
napoleon_numpy_docstring = True
napoleon_preprocess_types = False
napoleon_use_rtype = False
napoleon_use_ivar = True
autodoc_typehints = "none"
autodoc_member_order = "bysource"
autodoc_default_options = {"members": True, "undoc-members": False}

#: each example writes its figures into a folder of its own; the scraper embeds the new ones
_OUT = Path(tempfile.mkdtemp(prefix="fjmodel-gallery-"))
atexit.register(shutil.rmtree, _OUT, ignore_errors=True)    # the PNGs are copied out


def _figure_scraper(block, block_vars, gallery_conf):
    """The PNGs the example wrote into its output folder since the last block, copied
    where sphinx-gallery keeps images, as its image directives."""
    from sphinx_gallery.scrapers import figure_rst
    out = _OUT / Path(block_vars["src_file"]).stem
    seen = block_vars.setdefault("fjmodel_seen", set())
    images = []
    paths = block_vars["image_path_iterator"]
    for png in sorted(out.rglob("*.png")) if out.exists() else []:
        if png in seen:
            continue
        seen.add(png)
        target = next(paths)
        shutil.copyfile(png, target)
        images.append(target)
    return figure_rst(images, gallery_conf["src_dir"])


def _argv(gallery_conf, script_vars):
    """The output folder an example is given (its first argument)."""
    out = _OUT / Path(script_vars["src_file"]).stem
    out.mkdir(parents=True, exist_ok=True)
    return [str(out)]


sphinx_gallery_conf = {
    "examples_dirs": [str(ROOT / "examples")],
    "gallery_dirs": ["auto_examples"],
    "filename_pattern": r"/[a-z_]+\.py$",             # run every example
    "ignore_pattern": r"handcoded_arm\.py$",          # a model the examples import
    "image_scrapers": (_figure_scraper,),
    "reset_argv": _argv,
    "within_subsection_order": "FileNameSortKey",
    "download_all_examples": False,
    "remove_config_comments": True,
    "abort_on_example_error": True,
    "plot_gallery": "True",
    "show_memory": False,
    "min_reported_time": 10_000,
}


from api_pages import write_api_pages  # noqa: E402

write_api_pages(HERE / "api")

# the tutorials' shell lines (!fjm ...) find the environment's fjm
os.environ["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}"
