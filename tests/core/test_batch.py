"""Batch calls: step_batch is a loop of step; step_bank steps independent controllers."""

import os
import subprocess
import sys
import threading

import astro_core
import numpy as np
import pytest

FIELDS = ("motors", "signs", "flips", "reversal", "port_words", "roll", "pitch", "theta_e", "k",
          "prop", "deriv", "integ", "depth", "esum", "pgauge", "gyros")


def random_inputs(rng, n):
    return (
        rng.integers(0, 4096, (n, 4)),
        rng.integers(0, 4096, (n, 3)),
        rng.integers(0, 256, (n, 3)),
        rng.integers(0, 256, (n, 3)),
    )


def configured(panel=0xEC, roll=30, pitch=-20):
    c = astro_core.Controller()
    c.set_gains(p=(9, 8, 7), d=(8, 8, 10), i=(6, 7))
    c.set_euler(roll, pitch)
    c.step([2048] * 4, [2048] * 3)
    c.set_panel(panel)
    return c


def assert_row_equals(batch, j, out):
    for f in FIELDS:
        got = batch[f][j]
        want = getattr(out, f)
        if isinstance(want, tuple):
            assert tuple(got.tolist()) == want, (f, j)
        else:
            assert got.item() == want, (f, j)
    zs = out.zero_step_ports
    assert tuple(batch["zero_step_ports"][j].tolist()) == (zs if zs is not None else (0,) * 5)


@pytest.mark.parametrize("panel", [0xEC, 0xEE, 0x1E, 0x80, 0x00])
def test_step_batch_equals_loop_of_step(panel):
    # GIVEN two identical controllers and 500 random cycles
    rng = np.random.default_rng(panel)
    a, b = configured(panel), configured(panel)
    g, r, t, h = random_inputs(rng, 500)
    # WHEN one runs the batch and the other a loop of step()
    batch = astro_core.step_batch(a, g, r, t, h)
    outs = [astro_core.step(b, g[j], r[j], t[j], h[j]) for j in range(500)]
    # THEN every row matches and the final states agree
    for j, o in enumerate(outs):
        assert_row_equals(batch, j, o)
    for attr in ("panel", "esum", "hold_depth", "pgadj", "gyroadj", "gains"):
        assert getattr(a, attr) == getattr(b, attr), attr
    assert batch["motors"].dtype == np.int8 and batch["motors"].shape == (500, 8)
    assert batch["roll"].dtype == np.float64 and batch["reversal"].dtype == np.bool_


def test_step_batch_continues_state_across_calls():
    rng = np.random.default_rng(1)
    a, b = configured(), configured()
    g, r, t, h = random_inputs(rng, 200)
    whole = astro_core.step_batch(a, g, r, t, h)
    first = astro_core.step_batch(b, g[:120], r[:120], t[:120], h[:120])
    second = astro_core.step_batch(b, g[120:], r[120:], t[120:], h[120:])
    for f in FIELDS:
        assert np.array_equal(whole[f], np.concatenate([first[f], second[f]])), f


def test_step_batch_accepts_integer_dtypes_and_none_hand_controllers():
    rng = np.random.default_rng(2)
    g, r, _, _ = random_inputs(rng, 50)
    a, b = configured(), configured()
    x = astro_core.step_batch(a, g.astype(np.uint16), r.astype(np.int32))
    y = astro_core.step_batch(b, g.tolist(), r.tolist(), np.full((50, 3), 128), np.full((50, 3), 128))
    for f in FIELDS:
        assert np.array_equal(x[f], y[f]), f


def test_fields_selects_arrays_with_same_values():
    # GIVEN the same run with all fields and with a selection
    rng = np.random.default_rng(5)
    g, r, t, h = random_inputs(rng, 300)
    full = astro_core.step_batch(configured(), g, r, t, h)
    part = astro_core.step_batch(configured(), g, r, t, h, fields=["motors", "roll", "esum"])
    # THEN only those keys come back, with identical values
    assert set(part) == {"motors", "roll", "esum"}
    for f in part:
        assert np.array_equal(part[f], full[f]), f
    bank = astro_core.ControllerBank(4)
    assert set(astro_core.step_bank(bank, g[:4], r[:4], fields=("signs",))) == {"signs"}


@pytest.mark.parametrize("junk", ["motors", ["motor"], [1], 5], ids=repr)
def test_fields_rejects_junk(junk):
    with pytest.raises(ValueError, match="fields"):
        astro_core.step_batch(astro_core.Controller(), np.full((1, 4), 2048), np.full((1, 3), 2048), fields=junk)


def test_step_batch_empty():
    out = astro_core.step_batch(configured(), np.zeros((0, 4), int), np.zeros((0, 3), int))
    assert out["motors"].shape == (0, 8)


def test_step_bank_equals_independent_controllers():
    # GIVEN 64 differently configured controllers, in a bank and as separate objects
    rng = np.random.default_rng(3)
    m = 64
    bank = astro_core.ControllerBank(m)
    singles = [astro_core.Controller() for _ in range(m)]
    for j in range(m):
        roll, pitch = int(rng.integers(-180, 181)), int(rng.integers(-90, 91))
        panel = int(rng.choice([0xEC, 0xEE, 0x1E, 0x80, 0xC0]))
        bank.set_euler(roll, pitch, index=j)
        bank.set_panel(panel, index=j)
        singles[j].set_euler(roll, pitch)
        singles[j].set_panel(panel)
    listed = [s.copy() for s in singles]
    for cycle in range(5):
        g, r, t, h = random_inputs(rng, m)
        # WHEN each steps one cycle
        out = astro_core.step_bank(bank, g, r, t, h)
        out_list = astro_core.step_bank(listed, g, r, t, h)
        # THEN row j is controller j's output, for a bank and for a list of Controllers
        for j in range(m):
            o = singles[j].step(g[j], r[j], t[j], h[j])
            assert_row_equals(out, j, o)
            assert_row_equals(out_list, j, o)
    for j in range(m):
        assert bank.controller(j).esum == singles[j].esum == listed[j].esum


def test_bank_from_controllers_copies():
    c = configured()
    bank = astro_core.ControllerBank(controllers=[c, c])
    assert len(bank) == 2
    assert bank.controller(1).panel == c.panel


def test_batch_runs_in_threads_without_interference():
    # GIVEN four threads stepping their own controllers (GIL released inside)
    rng = np.random.default_rng(4)
    g, r, t, h = random_inputs(rng, 20000)
    expected = astro_core.step_batch(configured(), g, r, t, h)
    results = [None] * 4

    def work(k):
        results[k] = astro_core.step_batch(configured(), g, r, t, h)

    threads = [threading.Thread(target=work, args=(k,)) for k in range(4)]
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    # THEN each equals the single-threaded result
    for res in results:
        for f in FIELDS:
            assert np.array_equal(res[f], expected[f]), f


# ---- bad input --------------------------------------------------------------------------

def good(n=3):
    return {"gauges": np.full((n, 4), 2048), "gyros": np.full((n, 3), 2048),
            "thc": np.full((n, 3), 128), "rhc": np.full((n, 3), 128)}


@pytest.mark.parametrize("arg", ["gauges", "gyros", "thc", "rhc"])
@pytest.mark.parametrize(
    "make",
    [
        lambda a: a.astype(float) + 0.5,
        lambda a: np.where(a == a, np.nan, 0.0),
        lambda a: a[:, :-1],
        lambda a: a[0],
        lambda a: a[None],
        lambda a: a[:-1],
        lambda a: a + 5000,
        lambda a: a - 5000,
        lambda a: a.astype(object) * 10**30,
        lambda a: "junk",
        lambda a: [[1, 2], [3]],
        lambda a: 7,
    ],
    ids=["float", "nan", "cols", "1d", "3d", "rows", "high", "negative", "huge", "str", "ragged", "scalar"],
)
def test_batch_rejects_junk(arg, make):
    # GIVEN one bad array WHEN passed to step_batch or step_bank THEN ValueError naming it
    kw = good()
    kw[arg] = make(kw[arg])
    ctl = astro_core.Controller()
    with pytest.raises(ValueError, match=arg):
        astro_core.step_batch(ctl, **kw)
    bank = astro_core.ControllerBank(3)
    with pytest.raises(ValueError):
        astro_core.step_bank(bank, **kw)


def test_batch_rejects_wrong_ctl_and_bank_size():
    with pytest.raises(ValueError, match="ctl"):
        astro_core.step_batch(None, **good())
    with pytest.raises(ValueError, match="controllers"):
        astro_core.step_bank(astro_core.ControllerBank(2), **good(3))
    with pytest.raises(ValueError, match=r"ctls\[1\]"):
        astro_core.step_bank([astro_core.Controller(), "x", astro_core.Controller()], **good(3))
    c = astro_core.Controller()
    with pytest.raises(ValueError, match=r"ctls\[1\]"):
        astro_core.step_bank([c, c, astro_core.Controller()], **good(3))
    with pytest.raises(ValueError, match="ctls"):
        astro_core.step_bank(5, **good(3))


def test_bank_setters_validate():
    bank = astro_core.ControllerBank(2)
    with pytest.raises(ValueError, match="index"):
        bank.set_panel(0x80, index=2)
    with pytest.raises(ValueError, match="panel"):
        bank.set_panel(300)
    with pytest.raises(ValueError, match="roll"):
        bank.set_euler(1.5, 0)
    with pytest.raises(ValueError, match=r"p\[0\]"):
        bank.set_gains(p=(256, 0, 0))
    with pytest.raises(ValueError, match="n"):
        astro_core.ControllerBank(-1)


def test_failed_batch_changes_no_state():
    c = configured()
    before = (c.esum, c.hold_depth, c.gyroadj)
    kw = good(10)
    kw["rhc"][9, 2] = 256
    with pytest.raises(ValueError, match=r"rhc\[9, 2\] = 256"):
        astro_core.step_batch(c, **kw)
    assert (c.esum, c.hold_depth, c.gyroadj) == before


def test_a_float_array_of_whole_counts_steps_as_the_integers():
    # GIVEN the same samples as int64 and as float64 (np.round's output)
    rng = np.random.default_rng(5)
    g, r = rng.integers(1500, 2600, (50, 4)), rng.integers(1900, 2200, (50, 3))
    a, b = astro_core.Controller(), astro_core.Controller()
    for c in (a, b):
        c.set_panel(0xEC)
    # WHEN batch-stepped THEN every output array is identical
    fa, fb = astro_core.step_batch(a, g.astype(float), r.astype(float)), astro_core.step_batch(b, g, r)
    assert all(np.array_equal(fa[k], fb[k]) for k in fb)
    # AND a float that is not a whole count is named with its row and column
    bad = g.astype(float)
    bad[7, 2] = 2000.5
    with pytest.raises(ValueError, match=r"gauges\[7, 2\] = 2000.5 is not an integer"):
        astro_core.step_batch(a, bad, r)


# A child interpreter with its address space capped, so an allocation the size of the batch's
# outputs fails there: the batch must raise MemoryError (a Rust `vec!` would abort instead).
_CAPPED_CHILD = r"""
import os, resource, sys
import numpy as np, astro_core
with open("/proc/self/status") as f:
    vm = next(int(l.split()[1]) * 1024 for l in f if l.startswith("VmSize:"))
n = 2**23                                        # inputs 470 MB as int64, outputs ~1 GB
gauges = np.full((n, 4), 2048, dtype=np.int64)
gyros = np.full((n, 3), 2048, dtype=np.int64)
resource.setrlimit(resource.RLIMIT_AS, (vm + gauges.nbytes + gyros.nbytes + 300 * 2**20,) * 2)
ctl = astro_core.Controller()
before = ctl.__getstate__()
try:
    astro_core.step_batch(ctl, gauges, gyros)
except MemoryError as e:
    print("MemoryError:", e)
else:
    print("no error")
print("state kept:", ctl.__getstate__() == before)
small = astro_core.step_batch(ctl, gauges[:5], gyros[:5])
print("still steps:", small["motors"].shape)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="RLIMIT_AS and /proc are Linux's")
def test_a_batch_too_big_for_memory_raises_memoryerror_not_abort():
    # GIVEN a process whose address space cannot hold the batch's outputs
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    # WHEN it steps the batch
    r = subprocess.run([sys.executable, "-c", _CAPPED_CHILD], capture_output=True, text=True, env=env, timeout=120)
    # THEN MemoryError is raised and named, the process lives on, the state is unchanged
    assert r.returncode == 0, r.stderr[-2000:]
    lines = r.stdout.splitlines()
    assert lines[0].startswith("MemoryError: a batch of 8388608 rows does not fit in memory"), r.stdout
    assert lines[1:] == ["state kept: True", "still steps: (5, 8)"]


_CAPPED_BROADCAST = r"""
import resource
import numpy as np, astro_core
with open("/proc/self/status") as f:
    vm = next(int(l.split()[1]) * 1024 for l in f if l.startswith("VmSize:"))
resource.setrlimit(resource.RLIMIT_AS, (vm + 300 * 2**20,) * 2)
huge = np.broadcast_to(np.array([2048, 2048, 1523, 2573]), (2**33, 4))  # a view: no memory
try:
    astro_core.step_batch(astro_core.Controller(), huge, np.broadcast_to(np.array([2048] * 3), (2**33, 3)))
except MemoryError as e:
    print("MemoryError")
except ValueError as e:
    print("ValueError:", e)
"""


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="RLIMIT_AS and /proc are Linux's")
def test_an_input_too_big_to_copy_raises_numpys_memoryerror():
    # GIVEN a broadcast view of 2**33 rows, whose contiguous copy cannot fit the capped
    # address space (capped, so the copy fails whatever the host's overcommit policy)
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1")
    # WHEN it is stepped
    r = subprocess.run([sys.executable, "-c", _CAPPED_BROADCAST], capture_output=True, text=True, env=env, timeout=120)
    # THEN numpy's MemoryError reaches the caller, not a ValueError blaming the values (all 2048)
    assert r.returncode == 0, r.stderr[-2000:]
    assert r.stdout.strip() == "MemoryError"
