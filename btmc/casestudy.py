"""Set-up shared by the case-study notebooks (``case_studies/``): find the
checkout, make the output directory, show pictures inline."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path


def find_root() -> Path:
    """The btmc checkout (the directory holding models/): ``$BTMC_ROOT``, the
    working directory or one of its parents, or the package's parent."""
    env = os.environ.get("BTMC_ROOT")
    here = Path.cwd().resolve()
    candidates = ([Path(env)] if env else []) + [here, *here.parents, Path(__file__).resolve().parents[1]]
    for c in candidates:
        if (c / "models" / "mobile_manipulator.yaml").is_file():
            return c
    raise FileNotFoundError("cannot find the btmc checkout (models/); set BTMC_ROOT")


def setup(name: str) -> tuple[Path, Path]:
    """``(ROOT, OUT)``: changes into the checkout (model paths as the CLI prints
    them: models/...) and makes the output directory, ``$BTMC_CASE_OUT`` or a
    fresh temporary one named after the case study."""
    root = find_root()
    os.chdir(root)
    out = Path(os.environ.get("BTMC_CASE_OUT") or tempfile.mkdtemp(prefix="btmc-%s-" % name))
    out.mkdir(parents=True, exist_ok=True)
    print("outputs in", out)
    return root, out


def show(path: Path) -> None:
    """Display a picture inline in Jupyter; print its path elsewhere."""
    try:
        from IPython import get_ipython
        if get_ipython() is not None:
            from IPython.display import Image, display
            display(Image(filename=str(path)))
            return
    except ImportError:
        pass
    print("picture:", path)
