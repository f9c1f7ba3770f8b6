"""The checkout's scripts under ``tools/`` as modules, for their tests.

``tools/`` is not part of the installed package: each script puts the checkout on
``sys.path`` and runs as ``python tools/<name>.py``; a test imports it from the source tree.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType

TOOLS = Path(__file__).resolve().parents[2] / "tools"
"""The checkout's ``tools/`` folder."""


def load_tool(name: str) -> ModuleType:
    """``tools/<name>.py``, imported as the module ``name`` (registered in ``sys.modules``).

    Raises:
        FileNotFoundError: If the checkout has no such script (naming its path).
    """
    path = TOOLS / f"{name}.py"
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no such tool (tests run from a source checkout)")
    spec = importlib.util.spec_from_file_location(name, path)
    module = sys.modules[name] = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module
