"""The stubs checked by mypy itself: stubtest against the native module, and a user's script
type-checked with --strict (what a researcher's editor will tell them)."""

import subprocess
import sys
import textwrap

USER_SCRIPT = """
import numpy as np
import astro_core

ctl = astro_core.Controller()
ctl.set_gains(p=(8, 8, 8), d=(8, 8, 10), i=(6, 7), depth=(40, 40, 40))
ctl.set_panel(0xEC)
ctl.set_euler(roll=45, pitch=0)
out = astro_core.step(ctl, gauges=[2048, 2048, 1523, 2573], gyros=[2048] * 3,
                      thc=[128] * 3, rhc=[128] * 3)
motors: tuple[int, ...] = out.motors
roll: float = out.roll + out.pitch
again = ctl.step(np.asarray([2048] * 4), np.asarray([2048] * 3))
batch = astro_core.step_batch(ctl, np.full((10, 4), 2048), np.full((10, 3), 2048))
rows: int = batch["motors"].shape[0]
plant = astro_core.Plant(seed=0)
reading = plant.step(np.zeros(8, dtype=np.int64), 0.4)
plant.push(0.0, 1.0, force=np.array([1.0, 0.0, 0.0]))
gauges: tuple[int, ...] = reading.gauges
"""

BAD_SCRIPT = """
import astro_core

ctl = astro_core.Controller()
ctl.set_panel("0xEC")
class Mine(astro_core.Controller): ...
"""


def _mypy(tmp_path, *args):
    return subprocess.run([sys.executable, "-m", *args], cwd=tmp_path, capture_output=True,
                          text=True, timeout=300)


def test_stubtest_finds_no_difference_between_stubs_and_the_native_module(tmp_path):
    # GIVEN the installed astro_core WHEN mypy's stubtest compares it with its .pyi
    r = _mypy(tmp_path, "mypy.stubtest", "astro_core")
    # THEN every name, signature, final class and positional-only parameter agrees
    assert r.returncode == 0, r.stdout + r.stderr


def test_a_user_script_type_checks_strictly_and_a_wrong_one_does_not(tmp_path):
    # GIVEN the README's calls, with numpy arrays where the runtime takes them
    (tmp_path / "good.py").write_text(textwrap.dedent(USER_SCRIPT))
    (tmp_path / "bad.py").write_text(textwrap.dedent(BAD_SCRIPT))
    # WHEN mypy --strict checks them against the stubs
    good = _mypy(tmp_path, "mypy", "--strict", "good.py")
    bad = _mypy(tmp_path, "mypy", "--strict", "bad.py")
    # THEN the right script is clean and the wrong one is caught on both lines
    assert good.returncode == 0, good.stdout + good.stderr
    assert bad.returncode == 1 and "bad.py:5" in bad.stdout and "bad.py:6" in bad.stdout, bad.stdout
