"""wbc: a declarative whole-body controller for humanoid robots.

Compile a task file (`compile`) or load a `program.json` (`load`), run the `Controller` on NumPy
arrays every tick and retune it live, or run a scenario closed loop in MuJoCo (`run_scenario`).
See docs/embedding.md and docs/tutorial.md of the repository.
"""

# The extension links MuJoCo's library (libmujoco.so.3.17.0, for `run_scenario`); importing the
# official bindings first loads the one their wheel ships, so that the extension finds it
# wherever it is installed, and one MuJoCo serves both.
import mujoco as _mujoco  # noqa: F401

from ._wbc import *  # noqa: F401,F403
from ._wbc import __version__  # noqa: F401
