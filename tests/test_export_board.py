"""The exported controller on a board (issue 31, findings 1-6): it refuses a finite-math build;
its header states the step's worst-case stack as ``-fstack-usage`` measures it; time is an integer
sample counter and the reference is computed in double, also in a float build; the parameters are
named members, checked entry by entry; parameter-only constants (the estimator's incomplete gamma
functions) are computed once, with no libm call that writes a global; the divergence bounds and
an output saturation are parameters; the saved state is a versioned blob with a structure hash
and a CRC that ``_state_load`` checks. Each against the exported files, built with the strict
flags (``cc -std=c99 -Wall -Wextra -Werror -pedantic -O2``) and called through ctypes."""

import ctypes
import re
import shutil
import subprocess

import numpy as np
import pytest

from fuzzadapt.export import compile_shared, find_compiler, law_parts
from fuzzadapt.export.blob import BlobError, blob_of, flats_of_blob
from fuzzadapt.export.build import FLAGS
from fuzzadapt.export.layout import ctypes_struct, set_values, values_of
from fuzzadapt.export.source import generate

PREFIX = "fa_b"
ROBOT, ENCODERS = "robot-deadzone", "robot-deadzone-encoders-1khz"


@pytest.fixture(scope="module")
def c_cache(tmp_path_factory):
    """One C build cache for the test run (the base temporary folder is the session's)."""
    return tmp_path_factory.getbasetemp() / "c-cache"


@pytest.fixture(scope="module")
def sources():
    """``sources(name)``: ``(parts, CSource)`` of a scenario's full export, made once."""
    made = {}

    def get(name):
        if name not in made:
            parts = law_parts(name)
            made[name] = parts, generate(parts, PREFIX)
        return made[name]

    return get


class Board:
    """The exported files of one scenario compiled into a library, with its structs."""

    def __init__(self, parts, csource, lib, real):
        self.parts, self.csource, self.lib = parts, csource, ctypes.CDLL(str(lib))
        derived = ctypes_struct(csource.derived, real=real)
        self.params = ctypes_struct(csource.params, [("derived", derived), ("ready", ctypes.c_uint32)], real=real)()
        self.state = ctypes_struct(csource.state, real=real)()
        self.real = real
        self.fn("params_check").restype = ctypes.c_char_p
        self.fn("status_name").restype = ctypes.c_char_p
        self.fn("state_save").restype = ctypes.c_uint32
        assert self.fn("params_default")(ctypes.byref(self.params)) == 0
        self.fn("init")(ctypes.byref(self.state))

    def fn(self, name):
        return getattr(self.lib, f"{PREFIX}_{name}")

    def member(self, name):
        return getattr(self.params, name)

    def update(self):
        return self.fn("params_update")(ctypes.byref(self.params))

    def why(self):
        text = self.fn("params_check")(ctypes.byref(self.params))
        return None if text is None else text.decode()

    def step(self, k, x):
        arr = (self.real * len(x))(*x)
        v = (self.real * self.parts.p)()
        status = self.fn("step")(ctypes.byref(self.state), ctypes.byref(self.params), ctypes.c_int64(k), arr, v)
        return status, np.array(list(v))

    def desired(self, k):
        xd = (self.real * self.parts.n)()
        self.fn("desired")(ctypes.byref(self.params), ctypes.c_int64(k), xd)
        return np.array(list(xd))

    def state_values(self):
        return values_of(self.state, self.csource.state)


@pytest.fixture(scope="module")
def board(sources, c_cache):
    """``board(name, float_build=False)``: the compiled export of a scenario, its defaults loaded."""
    libs = {}

    def get(name, float_build=False):
        parts, csource = sources(name)
        key = (name, float_build)
        if key not in libs:
            libs[key] = compile_shared(csource.files(), flags=("-DFA_REAL_FLOAT",) if float_build else (),
                                       directory=c_cache)[0]
        return Board(parts, csource, libs[key], ctypes.c_float if float_build else ctypes.c_double)

    return get


def _measured(parts, x=None):
    """A measurement near the reference at sample 0 (x, or y with an estimator)."""
    x = parts.online.desired_state(0.0) + 0.05 if x is None else np.asarray(x)
    return x[list(parts.offsets())] if parts.has_estimator else x


# --- finding 1: -ffast-math ------------------------------------------------------------------------

@pytest.mark.parametrize("flag", ["-ffast-math", "-ffinite-math-only", "-Ofast"])
def test_a_finite_math_build_is_refused(sources, tmp_path, flag):
    _, csource = sources(ROBOT)
    for name, text in csource.files().items():
        (tmp_path / name).write_text(text)
    cc = find_compiler()
    plain = subprocess.run(cc + list(FLAGS) + ["-fsyntax-only", f"{PREFIX}.c"], cwd=tmp_path, capture_output=True,
                           text=True)
    assert plain.returncode == 0, plain.stderr
    fast = subprocess.run(cc + list(FLAGS) + [flag, "-fsyntax-only", f"{PREFIX}.c"], cwd=tmp_path,
                          capture_output=True, text=True)
    assert fast.returncode != 0 and "would remove the NaN and divergence checks" in fast.stderr, fast.stderr


# --- finding 2: the stack -----------------------------------------------------------------------------

def _worst_stack(ci_text, root):
    """The deepest path of stack from ``root`` in gcc's -fcallgraph-info=su graph (no recursion)."""
    frames = {m.group(1): int(m.group(2)) for m in
              re.finditer(r'node: \{ title: "([^"]+)" label: "[^"]*?\\n[^"]*?\\n(\d+) bytes', ci_text)}
    calls = {}
    for m in re.finditer(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"', ci_text):
        calls.setdefault(m.group(1), set()).add(m.group(2))

    def deepest(fn, seen=()):
        assert fn not in seen, f"recursion through {fn}"
        return frames.get(fn, 0) + max([deepest(g, seen + (fn,)) for g in calls.get(fn, ())] or [0])

    return deepest(root)


def _gcc():
    cc = find_compiler()
    version = subprocess.run(cc + ["--version"], capture_output=True, text=True).stdout
    return cc if "gcc" in version.lower() or "free software foundation" in version.lower() else None


@pytest.mark.parametrize("name", [ROBOT, ENCODERS])
def test_the_header_states_the_step_s_stack_within_10_percent(sources, tmp_path, name):
    cc = _gcc()
    if cc is None:
        pytest.skip("-fcallgraph-info needs gcc (10 or later)")
    _, csource = sources(name)
    for fname, text in csource.files().items():
        (tmp_path / fname).write_text(text)
    stated = {build: int(v) for build, v in zip(("float", "double"), re.findall(
        r"#define FA_B_STACK_BYTES (\d+)", csource.header))}
    for build, extra in (("double", []), ("float", ["-DFA_REAL_FLOAT"])):
        r = subprocess.run(cc + list(FLAGS) + extra + ["-c", "-fcallgraph-info=su", "-o", f"{build}.o",
                                                       f"{PREFIX}.c"], cwd=tmp_path, capture_output=True, text=True)
        if r.returncode != 0 and "callgraph-info" in r.stderr:
            pytest.skip("this gcc has no -fcallgraph-info")
        assert r.returncode == 0, r.stderr
        measured = _worst_stack((tmp_path / f"{build}.ci").read_text(), f"{PREFIX}_step")
        assert abs(stated[build] - measured) <= 0.1 * measured, (build, stated[build], measured)
        assert stated[build] == csource.stack[build]


@pytest.mark.skipif(shutil.which("arm-none-eabi-gcc") is None, reason="no arm-none-eabi-gcc")
def test_the_stack_on_a_cortex_m7_is_the_stated_one(sources, tmp_path):
    _, csource = sources(ROBOT)
    for fname, text in csource.files().items():
        (tmp_path / fname).write_text(text)
    r = subprocess.run(["arm-none-eabi-gcc", *FLAGS, "-mcpu=cortex-m7", "-mfpu=fpv5-d16", "-mfloat-abi=hard",
                        "-mthumb", "-c", "-fcallgraph-info=su", "-o", "m7.o", f"{PREFIX}.c"], cwd=tmp_path,
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    measured = _worst_stack((tmp_path / "m7.ci").read_text(), f"{PREFIX}_step")
    assert abs(csource.stack["double"] - measured) <= 0.1 * measured, (csource.stack["double"], measured)


# --- finding 3: time ----------------------------------------------------------------------------------

def test_time_is_a_sample_counter_and_the_reference_resolves_it_in_a_float_build(board):
    """After 2^14 s (at 10 kHz, sample 163 840 000) two samples of a float build still get two
    times: xd(k) and xd(k + 1) are the double reference's, rounded once to float."""
    b = board(ROBOT, float_build=True)
    dt = b.parts.dt
    k = int(2 ** 14 / dt)
    want = b.parts.online.desired_state(np.array([k, k + 1]) * dt)
    got = np.stack([b.desired(k), b.desired(k + 1)])
    scale = np.max(np.abs(want))
    np.testing.assert_allclose(got, want, rtol=0, atol=2e-7 * scale)
    step = want[1] - want[0]
    assert np.all(np.abs((got[1] - got[0]) - step) <= 1e-2 * np.abs(step) + 4e-7 * scale)
    assert "int64_t k" in b.csource.header and re.search(r"fa_b_step\([^)]*int64_t k", b.csource.header)


# --- finding 4: the parameters ------------------------------------------------------------------------

@pytest.mark.parametrize("name,member,value,named", [
    (ENCODERS, "estimator_t", 0.0, "estimator.T: every entry must be finite and > 0"),
    (ROBOT, "controller_gamma1", -1.0, "controller.gamma1: every entry must be finite and > 0"),
    (ROBOT, "controller_lam", float("nan"), "controller.lam: every entry must be finite"),
    (ROBOT, "controller_approximators_0_basis_hi", None, "controller.approximators[0].basis: every interval must "
                                                        "be non-empty"),
    (ROBOT, "limits_state", -1.0, "limits.state: must be > 0"),
])
def test_a_bad_parameter_is_named_and_no_step_runs_on_it(board, name, member, value, named):
    b = board(name)
    value = b.member("controller_approximators_0_basis_lo")[0] if value is None else value
    if isinstance(b.member(member), float):
        setattr(b.params, member, value)
    else:
        b.member(member)[0] = value
    assert b.update() == 5 and b.why().startswith(named), b.why()
    before = b.state_values()
    status, _ = b.step(0, _measured(b.parts))
    assert b.fn("status_name")(status).decode() == "params"
    assert all(np.array_equal(a, c, equal_nan=True) for a, c in zip(before, b.state_values()))


def test_the_member_names_are_the_parameters(sources):
    _, csource = sources(ROBOT)
    names = {m.label: m.name for m in csource.params}
    assert names["controller.gamma1"] == "controller_gamma1" and names["dt"] == "dt"
    assert "fa_real controller_gamma1[2];" in csource.header and "fa_time dt;" in csource.header
    assert "f64[" not in csource.header and "f64[" not in csource.source


# --- finding 5: parameter-only constants, no signgam --------------------------------------------------

def _function(source, name):
    start = source.index(f"{name}(")
    start = source.rindex("\n", 0, start)
    return source[start:source.index("\n}\n", start)]


def test_the_estimator_s_constants_are_computed_once_and_no_global_is_written(sources):
    _, csource = sources(ENCODERS)
    law, prepare = _function(csource.source, "fa_b_law"), _function(csource.source, "fa_b_prepare")
    assert "fa_igamma(" in prepare and "fa_igamma(" not in law  # the exact discretisation's P(k, dt / T)
    assert not re.search(r"(?<![a-z_])lgamma[f]?\(", csource.source)  # libm's lgamma writes signgam
    assert "signgam" not in csource.source


# --- finding 6: limits and saturation -----------------------------------------------------------------

def test_the_limits_are_parameters_and_the_output_saturates(board):
    b = board(ROBOT)
    source = b.csource.source
    law = _function(source, "fa_b_law")
    for literal in ("1000000.0", "1000000000.0", "25.0"):  # the default bounds: members now, not literals
        assert f"FA_C({literal})" not in law
    x = _measured(b.parts)
    b.params.limits_state = 0.5 * float(np.max(np.abs(x)))
    assert b.update() == 0
    status, _ = b.step(0, x)
    assert b.fn("status_name")(status).decode() == "state"
    b.params.limits_state = 1e6
    b.update()
    start = b.state_values()
    status, v_free = b.step(0, x)
    free_state = b.state_values()
    assert status == 0 and np.max(np.abs(v_free)) > 0
    set_values(b.state, b.csource.state, start)
    cap = 0.5 * float(np.max(np.abs(v_free)))
    b.member("limits_v_max")[:] = [cap] * b.parts.p
    b.update()
    status, v_cap = b.step(0, x)
    assert status == 0 and np.array_equal(v_cap, np.clip(v_free, -cap, cap))
    assert all(np.array_equal(a, c) for a, c in zip(free_state, b.state_values()))  # the law's own update


def test_the_projection_bounds_are_parameters(board):
    """``k0_bound`` (8 in the robot's recommended law) is read from the parameters, not a literal:
    k0 is projected onto [0, controller_modifications_k0_bound] at each step, whatever that is set to."""
    b = board("robot-deadzone-recommended-1khz")
    assert "FA_C(8.0)" not in _function(b.csource.source, "fa_b_law")
    assert b.params.controller_modifications_k0_bound == 8.0
    x = _measured(b.parts)
    k0 = next(m for m in b.csource.state if m.label == "[k0]")
    start = b.state_values()
    for bound in (8.0, 2.0):
        set_values(b.state, b.csource.state, start)
        getattr(b.state, k0.name)[:] = [7.5] * b.parts.p
        b.params.controller_modifications_k0_bound = bound
        assert b.update() == 0
        status, _ = b.step(0, x)
        after = np.array(list(getattr(b.state, k0.name)))
        assert status == 0 and np.all(after <= bound) and np.all(after >= min(bound, 7.5)), (bound, after)
    b.params.controller_modifications_k0_bound = 0.0
    assert b.update() == 5 and b.why().startswith("controller.modifications.k0_bound: must be finite and > 0")


# --- finding 7 (the saved state): a checked blob ------------------------------------------------------

def test_the_state_blob_is_versioned_hashed_and_checked(board):
    b = board(ENCODERS)
    x = _measured(b.parts)
    for k in range(3):
        assert b.step(k, x + 0.01 * k)[0] == 0
    size = int(re.search(r"#define FA_B_STATE_BLOB_BYTES (\d+)u", b.csource.header).group(1))
    blob = (ctypes.c_uint8 * size)()
    assert b.fn("state_save")(ctypes.byref(b.state), blob) == size
    data = bytes(blob)
    flats = flats_of_blob(data, b.parts)
    state = b.state_values()
    assert all(np.array_equal(a, c) for a, c in zip(b.parts.state_leaves(flats), state))
    assert blob_of(flats, b.parts) == data  # Python writes what the C writes

    load = b.fn("state_load")
    fresh = board(ENCODERS)
    assert load(ctypes.byref(fresh.state), blob, size) == 0
    assert all(np.array_equal(a, c) for a, c in zip(fresh.state_values(), state))
    other = board(ROBOT)
    bad = bytearray(data)
    bad[40] ^= 0x01  # one bit of one entry
    for damaged, length in ((bytes(bad), size), (data[:-1], size - 1)):
        before = fresh.state_values()
        buf = (ctypes.c_uint8 * len(damaged)).from_buffer_copy(damaged)
        assert b.fn("status_name")(load(ctypes.byref(fresh.state), buf, length)).decode() == "blob"
        assert all(np.array_equal(a, c) for a, c in zip(fresh.state_values(), before))
    with pytest.raises(BlobError, match="CRC"):
        flats_of_blob(bytes(bad), b.parts)
    robot_blob = blob_of(other.parts.initial_state(), other.parts)
    buf = (ctypes.c_uint8 * len(robot_blob)).from_buffer_copy(robot_blob)
    assert load(ctypes.byref(fresh.state), buf, len(robot_blob)) != 0  # another structure
    with pytest.raises(BlobError, match="another controller structure|bytes"):
        flats_of_blob(robot_blob, b.parts)


# --- finding 7: the code as a reviewer reads it -------------------------------------------------------

def test_the_code_is_named_after_the_python_and_within_120_columns(sources):
    for name in (ROBOT, ENCODERS):
        _, csource = sources(name)
        for text in (csource.header, csource.source):
            assert max(len(line) for line in text.split("\n")) <= 120
        law = _function(csource.source, "fa_b_law")
        assert re.search(r"\bfa_real (S|strength|theta|b)_\d+\b", law)  # named after the Python variables
        assert not re.search(r"for \(int i\d+ = 0; i\d+ < 1;", csource.source)  # no loop of one trip
        assert not re.search(r"\((\w+) \? ([\w().-]+) : \2\)", csource.source)  # no selection of one value
        assert not re.search(r"\((0|1) \? ", csource.source)  # no constant selector
