"""Where the shipped data lives: robot models, controller configs, policies, HIL scenarios.

A wheel carries ``models/``, ``controllers/``, ``policies/`` and ``hil/`` inside the package under
``anthro_stack/_data/``; a checkout (or an editable install) has them at the repository root. One
helper resolves both, so no caller builds paths by hand.
"""

from __future__ import annotations

from pathlib import Path

_PACKAGE_DIR = Path(__file__).resolve().parent
_DATA_FOLDERS = ("models", "controllers", "policies", "hil")


def data_dir(folder: str) -> Path:
    """Return the directory of a shipped data folder (``models``, ``controllers``, ...)."""
    if folder not in _DATA_FOLDERS:
        raise ValueError(f"unknown data folder {folder!r}; valid: {', '.join(_DATA_FOLDERS)}")
    for candidate in (_PACKAGE_DIR / "_data" / folder, _PACKAGE_DIR.parent / folder):
        if candidate.is_dir():
            return candidate
    raise FileNotFoundError(
        f"data folder {folder!r} not found next to the package ({_PACKAGE_DIR}); "
        "is the installation complete?"
    )


def controller_config_path(name: str = "controller") -> Path:
    """Path of a controller TOML file in ``controllers/``."""
    path = data_dir("controllers") / f"{name}.toml"
    if not path.is_file():
        valid = sorted(p.stem for p in data_dir("controllers").glob("*.toml"))
        raise FileNotFoundError(f"no controller config {name!r}; valid: {', '.join(valid)}")
    return path
