"""Seeded fuzz of every Python entry point of sinew, run in a subprocess by test_fuzz.py so
that a crash (segfault, abort) shows as a failing return code instead of killing pytest.

    python fuzz_driver.py CATEGORY [--seed S] [--cases N]

Every call may raise an ``Exception`` subclass (counted); anything else escaping — notably
pyo3's ``PanicException``, a ``BaseException`` — is a failure, as is a returned value that is
not finite where the stub (``sinew/_sinew.pyi``) promises numbers. Before each call the case
is written to stderr (so the last line names the call that crashed); at the end one JSON line
with the counts goes to stdout. Exit status 0 when there were no failures, 1 otherwise."""

from __future__ import annotations

import argparse
import collections
import json
import math
import os
import re
import sys
import tempfile
import time
import traceback
from pathlib import Path

import numpy as np

import sinew

ROOT = Path(__file__).resolve().parents[3]
HANDS = sorted((ROOT / "hands").glob("**/*.urdf"))
SCENARIOS = sorted((ROOT / "hands").glob("**/scenarios/*.toml"))
LAWS = ["tendon_space", "joint_space", "tendon_space_pi", "joint_space_pi"]
MODES = ["stiffness", "impedance", "torque"]


#: The built-in classes of bad-input errors: sinew raises its subclasses of them.
PLAIN = (TypeError, ValueError, OverflowError, IndexError, KeyError)


class Fuzz:
    def __init__(self, seed: int):
        self.rng = np.random.default_rng(seed)
        self.calls = 0
        self.raised = collections.Counter()
        self.failures = []
        self.examples = {}

    # -- running calls -------------------------------------------------------------------

    def call(self, desc, fn, check=None):
        """fn() with its exceptions counted; check(result) for what is returned."""
        self.calls += 1
        sys.stderr.write(f"{self.calls}: {desc}\n")
        sys.stderr.flush()
        try:
            result = fn()
        except Exception as e:  # noqa: BLE001 - the point: any Exception is allowed
            self.raised[type(e).__name__] += 1
            if isinstance(e, PLAIN) and not isinstance(e, sinew.SinewError):
                # Bad input must raise sinew's subclass of the built-in class.
                self.failures.append(f"{desc}: a plain {type(e).__name__}, not a sinew exception: {str(e)[:200]}")
            self.examples.setdefault(type(e).__name__, []).append(f"{desc} -> {str(e)[:300]}")
            if not str(e) and not isinstance(e, (OverflowError, MemoryError)):
                # An exception should say something; not a crash, but worth reporting.
                self.raised[f"{type(e).__name__} (empty message)"] += 1
            return None
        except BaseException as e:  # the failures this fuzz looks for
            self.failures.append(f"{desc}: {type(e).__module__}.{type(e).__name__}: {e}")
            return None
        if check is not None:
            try:
                check(result)
            except AssertionError as e:
                self.failures.append(f"{desc}: returned {short(result)}: {e}")
            except Exception as e:  # noqa: BLE001 - reading the result failed
                self.failures.append(f"{desc}: reading the result raised {type(e).__name__}: {e}")
        return result

    def must_raise(self, desc, fn, limit_s=None):
        """fn() must raise a sinew exception (within ``limit_s`` seconds when given)."""
        self.calls += 1
        sys.stderr.write(f"{self.calls}: {desc} (must raise)\n")
        sys.stderr.flush()
        start = time.perf_counter()
        try:
            result = fn()
        except sinew.SinewError as e:
            self.raised[type(e).__name__] += 1
        except BaseException as e:  # noqa: BLE001 - anything else is a failure here
            self.failures.append(f"{desc}: raised {type(e).__module__}.{type(e).__name__}, not a sinew exception: {e}")
        else:
            self.failures.append(f"{desc}: accepted, returned {short(result)}")
        took = time.perf_counter() - start
        if limit_s is not None and took > limit_s:
            self.failures.append(f"{desc}: took {took:.1f} s (limit {limit_s} s)")

    # -- garbage -------------------------------------------------------------------------

    def pick(self, items):
        return items[int(self.rng.integers(len(items)))]

    def chance(self, p):
        return self.rng.random() < p

    def number(self):
        return self.pick(
            [
                float("nan"), float("inf"), -float("inf"), 1e308, -1e308, 5e-324, -5e-324, 0.0, -0.0,
                1e-300, 1e300, -1.0, 1.0, 2.0, 100.0, 1e6,
            ]
        )

    def scalar(self, valid=1.0):
        """A float argument: often valid, else garbage of every type."""
        if self.chance(0.4):
            return valid * float(self.rng.uniform(0.5, 2.0))
        return self.pick(
            [
                self.number(), self.number(), self.number(), "1.0", None, 10**400, -(10**400), True,
                np.float32(1.5), complex(1, 1), [1.0], np.array([1.0]), np.array(1.0), object(), b"1",
                np.int64(3), 0, -7,
            ]
        )

    def integer(self):
        return self.pick([-1, 0, 1, 2, 3, 2**31, 2**63, 2**64, 10**30, 1.5, "1", None, True, np.int64(2), -(2**63)])

    def text(self, valid):
        return self.pick(
            list(valid)
            + ["", "\x00", "é", "x" * 100_000, None, 1, b"joint_space", " " + valid[0], valid[0].upper(),
               "\ud800", valid[0] + "\x00", object()]
        )

    def values(self, n):
        """n floats, mostly modest, sometimes extreme."""
        v = self.rng.normal(size=n) * self.pick([1e-9, 1e-3, 0.1, 1.0, 10.0, 1e6])
        if n and self.chance(0.3):
            v[int(self.rng.integers(n))] = self.number()
        return v

    def array(self, n, valid=None):
        """An argument meant to be an (n,) float array: often valid, else garbage."""
        if valid is not None and self.chance(0.4):
            return np.array(valid, dtype=float)
        kind = int(self.rng.integers(26))
        v = self.values(max(n, 0))
        if kind == 0:
            return v
        if kind == 1:
            return self.values(max(n - 1, 0))
        if kind == 2:
            return self.values(n + 1)
        if kind == 3:
            return np.zeros(0)
        if kind == 4:
            return v.astype(np.int64)
        if kind == 5:
            return v.astype(np.float32)
        if kind == 6:
            return v.astype(np.complex128)
        if kind == 7:
            return v.astype(bool)
        if kind == 8:
            return v.astype(object)
        if kind == 9:
            return v.reshape(1, -1)
        if kind == 10:
            return v.reshape(-1, 1)
        if kind == 11:
            return np.float64(1.0)
        if kind == 12:
            return list(v)
        if kind == 13:
            return tuple(v)
        if kind == 14:
            return list(v[:-1]) + ["x"] if n else ["x"]
        if kind == 15:
            return [list(v), [1.0]]  # ragged
        if kind == 16:
            return self.pick([None, "abc", b"abc", {}, object(), 1.0, set()])
        if kind == 17:
            return np.arange(2 * n, dtype=float)[::2] * 0.01  # not contiguous
        if kind == 18:
            ro = v.copy()
            ro.setflags(write=False)
            return ro
        if kind == 19:
            return v.astype(">f8")  # big-endian
        if kind == 20:
            return np.full(n, self.number())
        if kind == 21:
            return np.zeros(self.pick([10**5, 10**6]))
        if kind == 22:
            return np.array(["1.0"] * n)
        if kind == 23:
            return memoryview(v.tobytes()) if n else memoryview(b"")
        if kind == 24:
            return np.zeros((2, 2, max(n, 1)))
        return np.asfortranarray(np.tile(v, (2, 1)))[:, 0] if n else v

    # -- checks of returned values -------------------------------------------------------

    @staticmethod
    def finite_array(x, shape=None):
        assert isinstance(x, np.ndarray), f"not an ndarray: {type(x)}"
        assert x.dtype == np.float64, f"dtype {x.dtype}"
        if shape is not None:
            assert x.shape == shape, f"shape {x.shape}, expected {shape}"
        assert np.all(np.isfinite(x)), "non-finite entries"

    def check_finger(self, f):
        n = f.n
        assert 1 <= n <= sinew.MAX_JOINTS, f"n = {n}"
        self.finite_array(f.R, (n, n + 1))
        self.finite_array(f.W, (n + 1,))
        self.finite_array(f.A, (n + 1, n))
        self.finite_array(f.a, (n + 1,))
        assert np.all(f.a > 0), "a not positive"
        assert math.isfinite(f.condition_number) and f.condition_number >= 1 - 1e-9
        assert math.isfinite(f.imbalance) and f.imbalance >= -1e-12
        assert 0 <= f.f_min < f.f_max and math.isfinite(f.f_max)
        assert len(f.joints) == n and len(f.tendons) == n + 1

    def check_hand(self, h):
        assert len(h) >= 1
        for f in h:
            self.check_finger(f)

    def check_command(self, n):
        def check(result):
            cmd, fault = result
            self.finite_array(cmd.x_d, (n + 1,))
            self.finite_array(cmd.f_d, (n + 1,))
            self.finite_array(cmd.tau_d, (n,))
            self.finite_array(cmd.correction, (n + 1,))
            assert math.isfinite(cmd.alpha) and 0.0 <= cmd.alpha <= 1.0, f"alpha {cmd.alpha}"
            if fault is None:
                assert cmd.fault is None
                assert 0.0 < cmd.alpha
            else:
                assert isinstance(fault.kind, str) and isinstance(fault.message, str)
                assert fault.kind in ("wrong_size", "non_finite", "tension_out_of_range", "out_of_range", "overflow", "posture", "other"), fault.kind
                assert np.all(cmd.correction == 0.0), "a fault moved the actuators"

        return check


def short(x, limit=400):
    """A repr short enough for a log line, complete for small arrays (to reproduce a case)."""
    if isinstance(x, np.ndarray):
        if x.size <= 12 and x.dtype.kind in "fiub":
            return f"np.array({x.tolist()!r}, dtype={x.dtype.str!r})"
        body = np.array2string(x.ravel()[:4], precision=3)
        return f"ndarray{x.shape}{x.dtype}{body}"
    if isinstance(x, str) and len(x) > 40:
        return f"str(len={len(x)}, {x[:20]!r}…)"
    if isinstance(x, (list, tuple)) and len(x) > 12:
        return f"{type(x).__name__}(len={len(x)})"
    if isinstance(x, (list, tuple)):
        return repr([float(v) if isinstance(v, np.floating) else v for v in x])
    try:
        r = repr(x)
    except Exception:  # noqa: BLE001
        r = f"<{type(x).__name__}>"
    return r if len(r) <= limit else r[:limit] + "…"


def args_desc(*args, **kwargs):
    parts = [short(a) for a in args] + [f"{k}={short(v)}" for k, v in kwargs.items()]
    return ", ".join(parts)


# ---------------------------------------------------------------------------------------
# Inputs that make sense, to get past validation.


def pretension(f):
    a = f.a
    return a * (f.f_min + 0.1 * (f.f_max - f.f_min)) / a.min()


def sensible(f, rng):
    n = f.n
    q = rng.uniform(-0.2, 0.2, n)
    fs = np.minimum(pretension(f) * rng.uniform(0.9, 1.1, n + 1), f.f_max)
    x = f.R.T @ q + fs / 20000.0
    return q, x, fs, np.zeros(n + 1)


def random_finger_matrix(rng, n):
    """A random tendon-controllable R (n × (n+1)) with radii ~ 1 cm."""
    null = rng.uniform(0.5, 1.5, n + 1)
    null /= np.linalg.norm(null)
    R = rng.normal(size=(n, n + 1)) * 0.01
    R -= np.outer(R @ null, null)
    return R, null


# ---------------------------------------------------------------------------------------
# Categories.


NUMBER_VALUES = ["NaN", "inf", "-inf", "1e999", "1e-320", "-0", "", "0x10", " 1", "1e308", "-1e308",
                 "4.9e-324", "1e-7", "-1", "abc", "1,5", "+.5", "٣"]


def mutate_text(fz: Fuzz, text: str) -> str:
    rng = fz.rng
    kind = int(rng.integers(13))
    if kind == 0:  # truncation
        return text[: int(rng.integers(len(text) + 1))]
    if kind == 1:  # character flips
        chars = list(text)
        for _ in range(int(rng.integers(1, 6))):
            chars[int(rng.integers(len(chars)))] = fz.pick(["<", ">", '"', "=", "/", "&", "\x00", "é", "\ud800", " ", "\n", "x", "-", "9", "\u2028"])
        return "".join(chars)
    if kind == 2:  # a number replaced
        matches = list(re.finditer(r'="(-?[0-9][0-9.eE+-]*)"', text))
        if not matches:
            return text
        m = fz.pick(matches)
        return text[: m.start(1)] + fz.pick(NUMBER_VALUES) + text[m.end(1) :]
    if kind == 3:  # a name made very long
        i = text.find('name="', int(rng.integers(len(text) + 1)))
        j = text.find('"', i + 6)
        if i < 0 or j < 0:
            return text
        return text[: i + 6] + "n" * fz.pick([257, 70_000]) + text[j:]
    lines = text.split("\n")
    if kind == 4:  # a line duplicated
        i = int(rng.integers(len(lines)))
        return "\n".join(lines[: i + 1] + lines[i:])
    if kind == 5:  # a line deleted
        i = int(rng.integers(len(lines)))
        return "\n".join(lines[:i] + lines[i + 1 :])
    if kind == 6:  # deep nesting
        depth = fz.pick([127, 129, 1000, 100_000])
        i = text.find("<link")
        return text[:i] + "<a>" * depth + "</a>" * depth + text[i:]
    if kind == 7:  # a DTD with entity expansion
        dtd = '<!DOCTYPE robot [<!ENTITY a "aaaaaaaaaa"><!ENTITY b "&a;&a;&a;&a;&a;&a;&a;&a;&a;&a;">]>'
        return text.replace("<robot", dtd + "<robot", 1).replace('<link name="', '<link name="&b;', 1)
    if kind == 8:  # namespace changed or removed
        return text.replace("urn:sinew:tendon:1", fz.pick(["urn:sinew:tendon:2", "", "urn:other"]), 1)
    if kind == 9:  # an attribute injected on a sinew element
        return text.replace("<sinew:route ", '<sinew:route bogus="1" ', 1)
    if kind == 10:  # the joints list shuffled / repeated / extended
        m = re.search(r'joints="([^"]*)"', text)
        if not m:
            return text
        names = m.group(1).split()
        new = fz.pick([names[::-1], names + names[:1], names * 3, [], names[:1], names + ["ghost"]])
        return text[: m.start(1)] + " ".join(new) + text[m.end(1) :]
    if kind == 11:  # a tendon removed
        i = text.find("<sinew:tendon ")
        j = text.find("</sinew:tendon>", i)
        return text if i < 0 else text[:i] + text[j + len("</sinew:tendon>") :]
    return text.replace("<sinew:internal", "<sinew:internal_x", 1) if fz.chance(0.5) else text + "\x00"


def fuzz_hand(fz: Fuzz, cases: int, tmp: Path):
    texts = [p.read_text(encoding="utf-8") for p in HANDS]
    loaded = 0
    for case in range(cases):
        text = fz.pick(texts)
        for _ in range(1 if fz.chance(0.7) else 2):
            text = mutate_text(fz, text)
        name = fz.pick(["<string>", "hand.urdf", "", "\x00", "é" * 300, None, 3]) if fz.chance(0.1) else "mutant.urdf"
        hand = fz.call(f"Hand.from_string(mutant #{case}, {short(name)})", lambda: sinew.Hand.from_string(text, name), fz.check_hand)
        if fz.chance(0.1):
            path = tmp / f"mutant{case}.urdf"
            try:
                path.write_text(text, encoding="utf-8", errors="surrogatepass")
            except (UnicodeError, OSError):
                path.write_bytes(text.encode("utf-8", errors="replace"))
            fz.call(f"Hand.load(mutant file #{case})", lambda: sinew.Hand.load(path), fz.check_hand)
        if hand is None:
            continue
        loaded += 1
        if fz.chance(0.2):
            _hostile_hand(fz, hand)
        for f in hand:
            c = fz.call(f"FingerController({f.name}) on mutant", lambda: sinew.FingerController(f, fz.pick(LAWS)))
            if c is not None:
                q, x, fs, xd = sensible(f, fz.rng)
                fz.call("tick on mutant", lambda: c.tick(q, x, fs, xd, q_d=q + 0.1), fz.check_command(f.n))
        if fz.chance(0.15):
            cl = fz.call("ClosedLoop(mutant)", lambda: sinew.ClosedLoop(hand))
            if cl is not None and cl.substeps <= 1000:
                for i in range(len(hand)):
                    fz.call("set_position", lambda: cl.set_position(i, np.full(cl.joints(i), 0.2)))
                if fz.call("tick(20)", lambda: cl.tick(20)) is None and cl.ticks == 20:
                    for i in range(len(hand)):
                        fz.call("q after tick", lambda: cl.q(i), lambda q: fz.finite_array(q))
    # Paths that are not hand files.
    fifo = tmp / "fifo.urdf"
    if hasattr(os, "mkfifo"):
        os.mkfifo(fifo)
    binary = tmp / "binary.urdf"
    binary.write_bytes(bytes(range(256)) * 4)
    utf16 = tmp / "utf16.urdf"
    utf16.write_bytes(texts[0].encode("utf-16"))
    for path in [tmp / "missing.urdf", tmp, fifo, binary, utf16, "/dev/null", "", "\x00", b"hand.urdf", 3, None,
                 Path("/"), "x" * 5000, str(HANDS[0]) + "\x00"]:
        fz.call(f"Hand.load({short(path)})", lambda: sinew.Hand.load(path), fz.check_hand)
    for text in [None, b"<robot/>", 3, "", "<robot/>", "\ufeff", "x" * 10**6, "<robot>" * 10**5]:
        fz.call(f"Hand.from_string({short(text)})", lambda: sinew.Hand.from_string(text), fz.check_hand)
    return {"loaded": loaded}


GRAVITIES = [(0.0, 0.0, -9.81), (float("nan"), 0.0, 0.0), (1e308,) * 3, (0.0, 0.0, -1000.0), (0.0, 0.0, -1000.1),
             (float("inf"), 0.0, 0.0), (5e-324, 0.0, 0.0), (-1e4, 0.0, 0.0)]


def _plausible_gravity(g):
    return all(math.isfinite(x) for x in g) and math.sqrt(sum(x * x for x in g)) <= 1000.0


def _hostile_hand(fz: Fuzz, hand):
    """Hand.bias and Hand.to_mjcf with garbage gravity and rates: an answer is finite, and
    non-finite or absurd gravity is refused (issue 25)."""
    i = int(fz.rng.integers(len(hand)))
    n = hand[i].n
    g = fz.pick(GRAVITIES)
    q_dot = fz.pick([np.zeros(n), np.full(n, 1e308), np.full(n, float("nan")), np.full(n, 10.0), fz.values(n)])
    desc = f"Hand.bias({i}, q=0, q_dot={short(q_dot)}, gravity={g!r})"
    if not _plausible_gravity(g) or not np.all(np.isfinite(q_dot)):
        fz.must_raise(desc, lambda: hand.bias(i, np.zeros(n), q_dot=q_dot, gravity=g))
    else:
        fz.call(desc, lambda: hand.bias(i, np.zeros(n), q_dot=q_dot, gravity=g), lambda h: fz.finite_array(h, (n,)))
    if not _plausible_gravity(g):
        fz.must_raise(f"Hand.to_mjcf(gravity={g!r})", lambda: hand.to_mjcf(gravity=g))
    name = fz.pick(["a\x00b", "a\nb", "\x1b[0m", "\x7f"])
    fz.must_raise(f"Hand.from_string(text, name={name!r})", lambda: sinew.Hand.from_string("<robot/>", name))


def fuzz_matrix(fz: Fuzz, cases: int, tmp: Path):
    built = 0
    rng = fz.rng
    for case in range(cases):
        n = int(rng.integers(0, 11))
        kind = int(rng.integers(6))
        if kind <= 1 and 1 <= n:
            R, null = random_finger_matrix(rng, n)
            R = R * fz.pick([1.0, 1.0, 1e-7, 1e-5, 1e3, 1e6])
            if kind == 1:
                R.flat[int(rng.integers(R.size))] = fz.number()
        elif kind == 2:
            R = rng.normal(size=(n, n + 1)) * fz.pick([1e-12, 1e-3, 1.0, 1e300])
        elif kind == 3:
            R = fz.pick([np.zeros((n, n + 1)), np.zeros((n + 1, n)), np.zeros((n, n)), np.zeros(0), np.zeros((0, 1)),
                         np.zeros((1, 0)), np.ones((2, 3, 4)), [[0.01, -0.01], [0.02]], [], [[]], "R", None, 1.0,
                         [[0.01, "x"]], np.array([[0.01, -0.01]], dtype=object), np.array([[1, -1]]),
                         np.array([[0.01, -0.01]], dtype=np.float32), np.array([[0.01 + 1j, -0.01]]),
                         np.ones((3, 8))[:, ::2] * 0.01, np.asfortranarray(rng.normal(size=(2, 3)) * 0.01),
                         np.full((n, n + 1), np.nan), np.matrix([[0.01, -0.01]]), np.zeros((9, 10))])
        elif kind == 4:
            R = np.array([[0.01, -0.01]]) * fz.pick([1.0, 1e-7, 1e3, 1e4, float("inf")])
        else:
            R, _ = random_finger_matrix(rng, max(n, 1))
            R = R.tolist()
        f_min = fz.scalar(5.0)
        f_max = fz.scalar(200.0)
        W = None
        if fz.chance(0.3):
            m = (n + 1) if n else 2
            W = fz.array(m, valid=rng.uniform(0.5, 1.5, m))
        name = fz.text(["finger"]) if fz.chance(0.1) else "finger"
        desc = f"Finger.from_matrix({short(R)}, {args_desc(f_min, f_max, W=W, name=name)})"
        f = fz.call(desc, lambda: sinew.Finger.from_matrix(R, f_min, f_max, W=W, name=name), fz.check_finger)
        if f is None:
            continue
        built += 1
        m = f.n + 1
        for _ in range(3):
            arg = fz.scalar(f.f_min)
            fz.call(f"required_f_max({short(arg)})", lambda: f.required_f_max(arg),
                    lambda r, arg=arg: _required_f_max(r, arg))
            ts = fz.array(m, valid=np.full(m, f.f_min))
            fz.call(f"apply({short(ts)})", lambda: f.apply(ts), _finite_apply)
        bad = np.full(m, f.f_min)
        bad[int(rng.integers(m))] = fz.pick([float("nan"), float("inf"), -float("inf"), 1e308])
        fz.must_raise(f"apply({short(bad)})", lambda: f.apply(bad))
        fz.must_raise("required_f_max(1e308)", lambda: f.required_f_max(1e308))
        fz.call("singular_values", lambda: f.singular_values, lambda s: fz.finite_array(s))
        fz.call("tendon_stiffness", lambda: f.tendon_stiffness, lambda s, m=m: _all_none(s, m))
    return {"built": built}


def _finite_apply(r):
    tau, t = r
    assert isinstance(tau, np.ndarray) and np.all(np.isfinite(tau)) and math.isfinite(t), f"{r!r}"


def _all_none(s, m):
    assert s == [None] * m, f"a matrix finger has no tendon stiffness: {s!r}"


def _required_f_max(r, arg):
    """f_min · max a / min a for a valid f_min: finite, at least f_min (garbage in: no check
    beyond the type, e.g. NaN gives NaN)."""
    assert isinstance(r, float), f"{r!r}"
    assert math.isfinite(r), f"{r!r} for f_min = {arg!r}"
    if isinstance(arg, (float, int)) and not isinstance(arg, bool) and math.isfinite(arg) and 0 <= arg <= 1e300:
        assert r >= arg * (1 - 1e-12), f"{r!r} for f_min = {arg!r}"


def _fingers_for_fuzz(fz: Fuzz):
    fingers = [f for p in HANDS for f in sinew.Hand.load(p)]
    for n in (1, 2, 5, 8):
        R, _ = random_finger_matrix(fz.rng, n)
        f = fz.call(f"from_matrix(random n={n})", lambda: sinew.Finger.from_matrix(R, 2.0, 500.0))
        if f is not None:
            fingers.append(f)
    return fingers


def fuzz_distributor(fz: Fuzz, cases: int, tmp: Path):
    fingers = _fingers_for_fuzz(fz)
    distributed = 0
    for case in range(cases):
        f = fz.pick(fingers)
        n = f.n
        f_min = fz.pick([None, None, f.f_min, fz.scalar(f.f_min)])
        f_max = fz.pick([None, None, f.f_max, fz.scalar(f.f_max)])
        method = fz.pick(["exact", "exact", "paper", fz.text(["exact", "paper"])])
        iterations = fz.pick([1, 1, 0, 5, fz.integer()])
        desc = f"Distributor({f.name}, {args_desc(f_min, f_max, method=method, iterations=iterations)})"
        d = fz.call(desc, lambda: sinew.Distributor(f, f_min, f_max, method, iterations))
        if d is None:
            continue
        lo, hi = d.f_min, d.f_max
        exact = d.method == "exact"

        def check_one(result, n=n, lo=lo, hi=hi, exact=exact):
            t, alpha, internal = result
            fz.finite_array(t, (n + 1,))
            assert math.isfinite(alpha) and 0.0 <= alpha <= 1.0, f"alpha {alpha}"
            assert math.isfinite(internal), f"t {internal}"
            if exact:
                tol = 1e-9 * hi
                assert np.all(t >= lo - tol) and np.all(t <= hi + tol), "tension out of bounds"

        for _ in range(4):
            tau = fz.array(n, valid=fz.rng.normal(size=n) * fz.pick([0.01, 0.1, 1.0, 1e3]))
            if fz.call(f"distribute({short(tau)})", lambda: d.distribute(tau), check_one) is not None:
                distributed += 1
        rows = fz.pick([0, 1, 7, 100])
        batch_kind = int(fz.rng.integers(8))
        taus = fz.rng.normal(size=(rows, n)) * 0.1
        if batch_kind == 1 and rows:
            taus[int(fz.rng.integers(rows)), int(fz.rng.integers(n))] = fz.number()
        elif batch_kind == 2:
            taus = fz.rng.normal(size=(rows, n + 1))
        elif batch_kind == 3:
            taus = taus.ravel()
        elif batch_kind == 4:
            taus = taus.astype(np.float32)
        elif batch_kind == 5:
            taus = np.asfortranarray(taus)
        elif batch_kind == 6:
            taus = fz.pick([None, "x", [[0.1] * n, [0.1]], np.zeros((2, 2, n)), taus.tolist(), taus[::-1]])
        elif batch_kind == 7:
            taus = np.zeros((rows, 2 * n))[:, ::2]
        threads = fz.pick([None, None, 1, 2, 0, -1, 257, 2**64, "2", 1.5])

        def check_batch(result, taus=taus, n=n, lo=lo, hi=hi, exact=exact):
            t, alpha, internal = result
            rows = np.asarray(taus).shape[0]
            fz.finite_array(t, (rows, n + 1))
            fz.finite_array(alpha, (rows,))
            fz.finite_array(internal, (rows,))
            assert np.all((alpha >= 0) & (alpha <= 1)), "alpha out of [0, 1]"
            if exact:
                tol = 1e-9 * hi
                assert np.all(t >= lo - tol) and np.all(t <= hi + tol), "tension out of bounds"

        fz.call(f"distribute_batch({short(taus)}, threads={short(threads)})", lambda: d.distribute_batch(taus, threads), check_batch)
    # Concurrent batches on one distributor (distribute_batch releases the GIL).
    import threading

    d = sinew.Distributor(fingers[0])
    taus = fz.rng.normal(size=(2000, fingers[0].n)) * 0.1

    def batches():
        for _ in range(10):
            fz.call("thread: distribute_batch", lambda: d.distribute_batch(taus, 2),
                    lambda r: fz.finite_array(r[0], (len(taus), fingers[0].n + 1)))
            fz.call("thread: distribute", lambda: d.distribute(taus[0]))

    threads = [threading.Thread(target=batches) for _ in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    # Extremes on every finger: one-hot torques at the edge of the float range, with bounds
    # up to the largest finite floats (the constructor accepts them).
    for f in fingers:
        for f_max in (None, 1e300, 1e308, 1.7e308):
            d = fz.call(f"Distributor({f.name}, None, {f_max!r})", lambda: sinew.Distributor(f, None, f_max))
            if d is None:
                continue
            for i in range(f.n):
                for value in (1e308, -1e308, 1.7e308, 5e-324, -0.0):
                    tau = np.zeros(f.n)
                    tau[i] = value
                    check = lambda r, n=f.n, lo=d.f_min, hi=d.f_max: _check_distribution(fz, r, n, lo, hi)
                    fz.call(f"Distributor({f.name}, f_max={f_max!r}).distribute({short(tau)})", lambda: d.distribute(tau), check)
    # Hostile bounds and thread counts (issue 25): refused at once.
    for f in fingers[:3]:
        taus = np.zeros((4, f.n))
        d = sinew.Distributor(f)
        for threads in (0, 5000, 10**6, 4 * (os.cpu_count() or 1) + 1):
            fz.must_raise(f"distribute_batch(threads={threads})", lambda: d.distribute_batch(taus, threads=threads), limit_s=1.0)
        for lo, hi in ((0.0, 5e-324), (0.0, 1e-300), (1.0, 1.0 + 1e-12), (0.0, 1e300)):
            fz.must_raise(f"Distributor({f.name}, f_min={lo}, f_max={hi})", lambda: sinew.Distributor(f, f_min=lo, f_max=hi))
    return {"distributed": distributed}


def _check_distribution(fz, result, n, lo, hi):
    t, alpha, internal = result
    fz.finite_array(t, (n + 1,))
    assert math.isfinite(alpha) and 0.0 <= alpha <= 1.0, f"alpha {alpha}"
    assert math.isfinite(internal), f"t {internal}"
    assert np.all(t >= lo - 1e-9 * hi) and np.all(t <= hi * (1 + 1e-9)), "tension out of bounds"


def fuzz_controller(fz: Fuzz, cases: int, tmp: Path):
    fingers = _fingers_for_fuzz(fz)
    ticks = 0
    for case in range(cases):
        f = fz.pick(fingers)
        n = f.n
        law = fz.pick(LAWS + [fz.text(LAWS)])
        mode = fz.pick(MODES + [fz.text(MODES)])
        kwargs = {}
        if fz.chance(0.3):
            kwargs["period"] = fz.scalar(1e-3)
        if fz.chance(0.2):
            kwargs["f_min"] = fz.scalar(f.f_min)
        if fz.chance(0.2):
            kwargs["f_max"] = fz.scalar(f.f_max)
        if fz.chance(0.2):
            kwargs["stiffness"] = fz.pick([fz.array(n, valid=np.ones(n)), fz.scalar(1.0)])
        if fz.chance(0.2):
            kwargs["damping"] = fz.array(n, valid=np.full(n, 0.01))
        if fz.chance(0.2):
            kwargs["method"] = fz.text(["exact", "paper"])
        if fz.chance(0.3):
            key = fz.pick(["k_p", "k_d", "k_p_internal", "k_i", "k_i_internal", "windup", "windup_joint",
                           "windup_internal", "integrator_k_i", "integrator_limit", "bogus", "", 3, None])
            value = fz.pick([fz.scalar(1e-4), fz.array(n, valid=np.full(n, 0.1)), "x", None, {}])
            kwargs["gains"] = fz.pick([{key: value}, "table_i", "table_ii", 3, [("k_p", 1.0)], {key: value, "k_d": fz.scalar(0.01)}])
        if fz.chance(0.1):
            kwargs["sensor_limits"] = fz.pick([False, True, None, "yes", 0])
        desc = f"FingerController({f.name}, {short(law)}, {short(mode)}, {args_desc(**kwargs)})"
        c = fz.call(desc, lambda: sinew.FingerController(f, law, mode, **kwargs))
        if c is None:
            continue
        fz.call("gains", lambda: c.gains)
        fz.call("stiffness", lambda: c.stiffness, lambda s: fz.finite_array(s, (n,)))
        for _ in range(6):
            q0, x0, f0, xd0 = sensible(f, fz.rng)
            q = fz.array(n, valid=q0)
            x = fz.array(n + 1, valid=x0)
            fs = fz.array(n + 1, valid=f0)
            xd = fz.pick([None, fz.array(n + 1, valid=xd0)])
            extra = {}
            for key, m in [("q_dot", n), ("q_d", n), ("q_dot_d", n), ("tau", n)]:
                if fz.chance(0.3):
                    extra[key] = fz.array(m, valid=np.zeros(m))
            res = fz.call(f"tick({args_desc(q, x, fs, xd, **extra)})", lambda: c.tick(q, x, fs, xd, **extra), fz.check_command(n))
            if res is not None:
                ticks += 1
            if fz.chance(0.15):
                setter = fz.pick(["set_stiffness", "set_k_d", "set_bounds", "reset"])
                if setter == "set_stiffness":
                    arg = fz.array(n, valid=np.ones(n))
                    fz.call(f"set_stiffness({short(arg)})", lambda: c.set_stiffness(arg))
                elif setter == "set_k_d":
                    arg = fz.scalar(0.01)
                    fz.call(f"set_k_d({short(arg)})", lambda: c.set_k_d(arg))
                elif setter == "set_bounds":
                    a, b = fz.scalar(f.f_min), fz.scalar(f.f_max)
                    fz.call(f"set_bounds({short(a)}, {short(b)})", lambda: c.set_bounds(a, b))
                else:
                    fz.call("reset()", c.reset)
        fz.call("last_command", lambda: c.last_command, lambda cmd: fz.finite_array(cmd.x_d, (n + 1,)))
    # HandController with garbage overrides and ticks.
    hands = [sinew.Hand.load(p) for p in HANDS]
    for case in range(max(cases // 10, 3)):
        hand = fz.pick(hands)
        overrides = fz.pick([
            None, {}, {hand.finger_names[0]: {"mode": fz.text(MODES)}}, {"ghost": {}},
            {hand.finger_names[0]: {"law": fz.text(LAWS), "gains": {"k_d": fz.scalar(0.01)}}},
            {hand.finger_names[0]: "torque"}, {hand.finger_names[0]: {"bogus": 1}}, [1, 2], "x",
            {hand.finger_names[-1]: {"period": fz.scalar(1e-3)}},
        ])
        law = fz.pick(LAWS + [fz.text(LAWS)])
        hc = fz.call(f"HandController({hand.name}, {short(law)}, fingers={short(overrides)})",
                     lambda: sinew.HandController(hand, law, fingers=overrides))
        if hc is None:
            continue
        for _ in range(4):
            ins = [sensible(f, fz.rng) for f in hand]
            qs = [fz.array(f.n, valid=i[0]) for f, i in zip(hand, ins)]
            xs = [i[1] for i in ins]
            fs = [i[2] for i in ins]
            if fz.chance(0.3):
                qs = fz.pick([qs[:-1], qs + qs, None, "x", np.zeros((len(hand), 3)), [None] * len(hand)])

            def check(out, hand=hand):
                assert isinstance(out, list) and len(out) == len(hand)
                for f, r in zip(hand, out):
                    fz.check_command(f.n)(r)

            fz.call(f"HandController.tick({short(qs)})", lambda: hc.tick(qs, xs, fs), check)
        key = fz.pick([0, -1, 99, "ghost", None, hand.finger_names[0], 1.5, 2**70])
        fz.call(f"HandController[{short(key)}]", lambda: hc[key])
    return {"ticks": ticks}


def fuzz_closed_loop(fz: Fuzz, cases: int, tmp: Path):
    hands = [sinew.Hand.load(p) for p in HANDS]
    ticked = 0
    for case in range(cases):
        hand = fz.pick(hands)
        kwargs = {}
        if fz.chance(0.3):
            kwargs["law"] = fz.pick(LAWS + [fz.text(LAWS)])
        if fz.chance(0.2):
            kwargs["control_period"] = fz.pick([1e-3, 2e-3, 0.0, -1e-3, float("nan"), 1e-7, 1.0, 1e300, "x", None])
        if fz.chance(0.2):
            kwargs["dt"] = fz.pick([None, 1e-4, 5e-5, 0.0, -1.0, float("nan"), float("inf"), 1e-9, 3e-4, 1.0, "x"])
        if fz.chance(0.2):
            kwargs["gravity"] = fz.pick([(0.0, 0.0, -9.81), (0.0, 0.0), (1e308, 0, 0), (float("nan"), 0, 0), "down",
                                         None, np.zeros(3), (2000.0, 0.0, 0.0), [0, 0, -9.81]])
        if fz.chance(0.1):
            kwargs["conduit_friction"] = fz.pick([False, True, None, "no", 0])
        if fz.chance(0.1):
            kwargs["seed"] = fz.integer()
        cl = fz.call(f"ClosedLoop({hand.name}, {args_desc(**kwargs)})", lambda: sinew.ClosedLoop(hand, **kwargs))
        if cl is None:
            continue
        names = cl.finger_names
        if cl.substeps > 2000:
            continue
        for _ in range(8):
            key = fz.pick(names + list(range(len(names))) + [-1, len(names), 99, None, "", "ghost", 1.5, True, 2**70, b"x"])
            which = fz.pick(["set_position", "set_torque", "set_external_torque", "read"])
            try:
                n = hand[key].n if isinstance(key, (int, str)) and not isinstance(key, bool) else 2
            except Exception:  # noqa: BLE001
                n = 2
            if which == "read":
                getter = fz.pick(["q", "q_dot", "x", "tensions", "finger_tensions", "measured_q", "torques", "command", "joints", "finger_index"])
                fz.call(f"{getter}({short(key)})", lambda: getattr(cl, getter)(key))
                continue
            value = fz.array(n, valid=fz.rng.uniform(-0.3, 0.3, n) * (0.05 if which != "set_position" else 1.0))
            fz.call(f"{which}({short(key)}, {short(value)})", lambda: getattr(cl, which)(key, value))
            count = fz.pick([1, 1, 5, 0, -1, 2**64, "2", None, 1.5, True])
            before = cl.ticks
            done = fz.call(f"tick({short(count)})", lambda: cl.tick(count)) is None and cl.ticks > before
            if done:
                ticked += 1
                for i in range(len(names)):
                    fz.call(f"q({i}) after tick", lambda: cl.q(i), lambda q: fz.finite_array(q, (hand[i].n,)))
                    fz.call(f"x({i}) after tick", lambda: cl.x(i), lambda x: fz.finite_array(x, (hand[i].n + 1,)))
                    fz.call(f"command({i}) after tick", lambda: cl.command(i),
                            lambda c: fz.finite_array(c.x_d, (hand[i].n + 1,)))
        fz.call("scenario_setpoints() on a hand loop", cl.scenario_setpoints)
    # Concurrent use: tick releases the GIL, so other threads may read, set or tick the same
    # loop meanwhile; that may raise (e.g. "already borrowed"), never crash.
    import threading

    cl = sinew.ClosedLoop(hands[0])
    names = cl.finger_names
    stop = threading.Event()

    def hammer():
        i = 0
        while not stop.is_set():
            i += 1
            key = names[i % len(names)]
            what = i % 4
            if what == 0:
                fz.call("thread: q", lambda: cl.q(key))
            elif what == 1:
                fz.call("thread: set_position", lambda: cl.set_position(key, np.full(cl.joints(key), 0.1)))
            elif what == 2:
                fz.call("thread: tick", lambda: cl.tick(2))
            else:
                fz.call("thread: command", lambda: cl.command(key).x_d)

    threads = [threading.Thread(target=hammer) for _ in range(3)]
    for t in threads:
        t.start()
    for _ in range(max(cases // 20, 5)):
        fz.call("main: tick(50)", lambda: cl.tick(50))
    stop.set()
    for t in threads:
        t.join()
    fz.call("q after the threads", lambda: cl.q(0), lambda q: fz.finite_array(q))
    for path in [SCENARIOS[0], tmp / "missing.toml", tmp, HANDS[0], None, 3, "", "\x00"]:
        for run in [0, -1, 99, "ghost", None, 1.5, 2**70]:
            cl = fz.call(f"from_scenario({short(path)}, {short(run)})", lambda: sinew.ClosedLoop.from_scenario(path, run))
            if cl is not None:
                fz.call("scenario_setpoints", cl.scenario_setpoints)
                fz.call("tick", lambda: cl.tick(3))
    return {"ticked": ticked}


def fuzz_scenario(fz: Fuzz, cases: int, tmp: Path):
    texts = {}
    for s in SCENARIOS:
        text = s.read_text(encoding="utf-8")
        m = re.search(r'^hand\s*=\s*"([^"]+)"', text, re.M)
        hand = (s.parent / m.group(1)).resolve().as_posix()
        texts[s.name] = text.replace(m.group(0), f'hand = "{hand}"', 1)
    ran = 0
    for case in range(cases):
        text = fz.pick(list(texts.values()))
        kind = int(fz.rng.integers(6))
        if kind == 0:
            text = text[: int(fz.rng.integers(len(text) + 1))]
        elif kind == 1:
            nums = list(re.finditer(r"(?<![\w.])-?[0-9][0-9.eE+-]*", text))
            m = fz.pick(nums)
            text = text[: m.start()] + fz.pick(["nan", "inf", "-inf", "1e308", "-1", "0", "1e-320", '"x"', "[]", "{}",
                                                "18446744073709551616", "true", "0.0"]) + text[m.end() :]
        elif kind == 2:
            chars = list(text)
            for _ in range(3):
                chars[int(fz.rng.integers(len(chars)))] = fz.pick(["[", "]", "=", '"', "\n", "x", "\x00", "{", "#"])
            text = "".join(chars)
        elif kind == 3:
            lines = text.split("\n")
            i = int(fz.rng.integers(len(lines)))
            text = "\n".join(lines[:i] + lines[i + 1 :])
        elif kind == 4:
            text = text.replace('mode = "stiffness"', fz.pick(['mode = "torque"', 'mode = "wiggle"', "mode = 3"]), 1)
        path = tmp / f"scenario{case}.toml"
        path.write_text(text, encoding="utf-8")
        duration = fz.pick([0.002, 0.003, 0.004])
        res = fz.call(f"simulate_raw(mutant #{case} kind {kind}, {duration})", lambda: sinew.simulate_raw(str(path), duration, "si", None))
        if res is not None:
            ran += 1
            summary, runs, warnings = res
            json.loads(summary)
            for r in runs:
                for tr in r["fingers"]:
                    for key in ("q", "f", "x", "x_d", "f_d", "tau_d"):
                        arr = np.asarray(tr[key])
                        if not np.all(np.isfinite(arr)):
                            fz.failures.append(f"mutant #{case}: non-finite {key} in the trace of {tr['name']}")
    for args in [
        (str(SCENARIOS[0]), float("nan"), "si", None),
        (str(SCENARIOS[0]), -1.0, "si", None),
        (str(SCENARIOS[0]), 0.0, "si", None),
        (str(SCENARIOS[0]), 1e-9, "si", None),
        (str(SCENARIOS[0]), 1e308, "si", None),
        (str(SCENARIOS[0]), float("inf"), "si", None),
        (str(SCENARIOS[0]), "1", "si", None),
        (str(SCENARIOS[0]), 0.002, "furlongs", None),
        (str(SCENARIOS[0]), 0.002, None, None),
        (str(SCENARIOS[0]), 0.002, "si", str(HANDS[0])),  # out_dir is a file
        (str(SCENARIOS[0]), 0.002, "si", "/dev/null/x"),
        (str(SCENARIOS[0]), 0.002, "si", "\x00"),
        (str(tmp), 0.002, "si", None),
        (str(HANDS[0]), 0.002, "si", None),
        (None, 0.002, "si", None),
        (3, None, "si", None),
    ]:
        fz.call(f"simulate_raw{short(args)}", lambda: sinew.simulate_raw(*args))
    for kwargs in [{"duration": 0.002, "out_dir": tmp / "out"}, {"duration": -3}, {"units": "imperial", "duration": 0.002}]:
        fz.call(f"simulate({args_desc(**kwargs)})", lambda: sinew.simulate(SCENARIOS[0], **kwargs))
    return {"ran": ran}


CATEGORIES = {
    "hand": (fuzz_hand, 1.0),
    "matrix": (fuzz_matrix, 2.0),
    "distributor": (fuzz_distributor, 1.0),
    "controller": (fuzz_controller, 1.0),
    "closed_loop": (fuzz_closed_loop, 0.3),
    "scenario": (fuzz_scenario, 0.2),
}


def main(argv=None):
    parser = argparse.ArgumentParser()
    parser.add_argument("category", choices=sorted(CATEGORIES))
    parser.add_argument("--seed", type=int, default=int(os.environ.get("SINEW_FUZZ_SEED", "20240611")))
    parser.add_argument("--cases", type=int, default=int(os.environ.get("SINEW_FUZZ_CASES", "5000")))
    args = parser.parse_args(argv)
    fn, weight = CATEGORIES[args.category]
    fz = Fuzz(args.seed + sorted(CATEGORIES).index(args.category))
    start = time.perf_counter()
    with tempfile.TemporaryDirectory() as tmp:
        try:
            extra = fn(fz, max(1, int(args.cases * weight)), Path(tmp))
        except BaseException:  # a bug of the driver itself (or of sinew outside fz.call)
            fz.failures.append("driver error:\n" + traceback.format_exc())
            extra = {}
    print(json.dumps({
        "category": args.category,
        "calls": fz.calls,
        "raised": dict(fz.raised),
        "failures": fz.failures,
        "examples": {k: v[:: max(1, len(v) // 5)][:5] for k, v in fz.examples.items()},
        "seconds": round(time.perf_counter() - start, 2),
        **extra,
    }))
    return 1 if fz.failures else 0


if __name__ == "__main__":
    sys.exit(main())
