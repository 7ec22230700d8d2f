"""sinew.Hand and sinew.Finger against the hand files themselves (read here with xml.etree),
numpy's linear algebra and `sinew check`; sinew.HandError against `sinew check` on broken
copies of the shipped hands."""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np
import pytest

import sinew
from _cli import run_cli
from _hands import HANDS_DIR, hand_files, hand_id, null_vector, p_inverse, parse_hand

HANDS = hand_files()
TOL = 1e-9


def test_there_are_hands():
    # The glob must find the shipped hands, else every parametrised test below is vacuous.
    names = {hand_id(p) for p in HANDS}
    assert {"examples/planar_2dof.urdf", "examples/gripper_3finger.urdf", "robonaut2/hand.urdf"} <= names


@pytest.fixture(scope="module", params=HANDS, ids=hand_id)
def loaded(request):
    path = request.param
    hand, ref = sinew.Hand.load(path), parse_hand(path)
    # Guided fingers: R at the reference posture from the file's pulley radii and the site
    # paths' lengths (to the accuracy of an extrapolated central difference, about 1e-14 m).
    ref.fingers = [rf.with_site_arms(hand[rf.name]) for rf in ref.fingers]
    return path, hand, ref


def test_hand_matches_file(loaded):
    path, hand, ref = loaded
    assert isinstance(hand, sinew.Hand)
    assert hand.name == ref.name
    assert hand.finger_names == [f.name for f in ref.fingers]
    assert len(hand) == len(ref.fingers)
    assert list(hand.fingers) == hand.finger_names
    assert [f.name for f in hand] == hand.finger_names
    for i, rf in enumerate(ref.fingers):
        assert rf.name in hand
        by_name, by_index, by_dict = hand[rf.name], hand[i], hand.fingers[rf.name]
        for f in (by_name, by_index, by_dict):
            assert f.name == rf.name
            assert f.joints == rf.joints
            assert f.tendons == rf.tendons
        assert "no such finger" not in hand
    with pytest.raises(LookupError):
        hand["no such finger"]
    with pytest.raises(LookupError):
        hand[len(ref.fingers)]


def test_source_is_the_path_given(loaded):
    path, hand, _ = loaded
    assert hand.source == str(path)
    again = sinew.Hand.load(str(path))
    assert again.source == str(path)
    assert again.finger_names == hand.finger_names


def test_finger_tendon_map(loaded):
    _, hand, ref = loaded
    for rf in ref.fingers:
        f = hand[rf.name]
        n = len(rf.joints)
        assert f.n == n
        R, W, A, a = f.R, f.W, f.A, f.a
        for arr in (R, W, A, a):
            assert isinstance(arr, np.ndarray) and arr.dtype == np.float64
            assert np.all(np.isfinite(arr))
        assert R.shape == (n, n + 1)
        assert W.shape == (n + 1,)
        assert A.shape == (n + 1, n)
        assert a.shape == (n + 1,)
        if rf.guided:
            np.testing.assert_allclose(R, rf.R, rtol=0, atol=1e-9)
        else:
            np.testing.assert_array_equal(R, rf.R)
        W_ref, A_ref, a_ref = p_inverse(rf.R, rf.W)
        np.testing.assert_allclose(W, W_ref, rtol=1e-12, atol=1e-12)
        scale = np.abs(A_ref).max()
        np.testing.assert_allclose(A, A_ref, rtol=1e-9, atol=1e-9 * scale)
        np.testing.assert_allclose(a, a_ref, rtol=1e-9, atol=1e-12)
        # P⁻¹ = [A a] for P = [R; W] (docs/algorithm.md): R A = I, R a = 0, W A = 0, W a = 1.
        np.testing.assert_allclose(R @ A, np.eye(n), atol=TOL)
        np.testing.assert_allclose(R @ a, np.zeros(n), atol=TOL)
        np.testing.assert_allclose(W @ A, np.zeros(n), atol=TOL * scale)
        assert W @ a == pytest.approx(1.0, abs=TOL)
        assert np.all(a > 0)
        if rf.W is None:
            # Default W: the positive unit null vector of R, so A = R⁺ (eq. 3).
            np.testing.assert_allclose(np.linalg.norm(W), 1.0, atol=1e-12)
            np.testing.assert_allclose(A, np.linalg.pinv(rf.R), rtol=1e-9, atol=1e-9 * scale)


def test_finger_figures(loaded):
    _, hand, ref = loaded
    imbalance = []
    for rf in ref.fingers:
        f = hand[rf.name]
        _, _, a_ref = p_inverse(rf.R, rf.W)
        ratio = a_ref.max() / a_ref.min()
        assert f.balanced == (ratio - 1.0 <= 1e-9)
        sv = np.linalg.svd(rf.R, compute_uv=False)
        np.testing.assert_allclose(np.sort(f.singular_values), np.sort(sv), rtol=1e-9)
        assert f.condition_number == pytest.approx(sv.max() / sv.min(), rel=1e-9)
        assert f.f_min == rf.f_min and f.f_max == rf.f_max
        assert f.bounds == (rf.f_min, rf.f_max)
        assert f.required_f_max(rf.f_min) == pytest.approx(rf.f_min * ratio, rel=1e-9)
        assert f.required_f_max(2.0) == pytest.approx(2.0 * ratio, rel=1e-9)
        assert f.tendon_stiffness == rf.stiffness
        assert f.tension_gauge == rf.tension_gauge
        imbalance.append((f.imbalance, ratio))
        rng = np.random.default_rng(7)
        tensions = rng.uniform(rf.f_min, rf.f_max, size=len(rf.tendons))
        tau, t = f.apply(tensions)
        np.testing.assert_allclose(tau, rf.R @ tensions, rtol=1e-12, atol=1e-12)
        assert t == pytest.approx(f.W @ tensions, rel=1e-12)
        # A list is an ArrayLike too.
        tau_list, _ = f.apply(list(tensions))
        np.testing.assert_array_equal(tau_list, tau)
    # Checked last, so that everything above is checked whatever it gives.
    for got, expected in imbalance:
        assert got == pytest.approx(expected, abs=1e-9), "imbalance is max a / min a"


def test_hand_matches_sinew_check(loaded):
    """The figures `sinew check --json` prints for the same file."""
    path, hand, _ = loaded
    out = run_cli(["--json", "check", path])
    assert out.returncode == 0, out.stderr
    report = json.loads(out.stdout)
    assert report["valid"] is True
    assert report["hand"] == hand.name
    assert [f["name"] for f in report["fingers"]] == hand.finger_names
    for cf in report["fingers"]:
        f = hand[cf["name"]]
        assert f.joints == cf["joints"] and f.tendons == cf["tendons"]
        np.testing.assert_allclose(f.R, np.array(cf["R"]), rtol=1e-12, atol=0)
        np.testing.assert_allclose(f.W, np.array(cf["W"]), rtol=1e-12, atol=1e-15)
        np.testing.assert_allclose(f.A, np.array(cf["A"]), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(f.a, np.array(cf["a"]), rtol=1e-12, atol=0)
        assert f.balanced == cf["balanced"]
        assert f.condition_number == pytest.approx(cf["condition_number"], rel=1e-12)
        assert (f.f_min, f.f_max) == (cf["f_min"], cf["f_max"])
        assert f.required_f_max(f.f_min) == pytest.approx(cf["f_max_required"], rel=1e-12)
        assert f.tension_gauge == cf["tension_gauge"]
    for cf in report["fingers"]:
        # The CLI's "imbalance" is the eq. 9 factor max a / min a, as the stub's.
        assert hand[cf["name"]].imbalance == pytest.approx(cf["imbalance"], abs=1e-12)


def test_from_string_equals_load(loaded):
    path, hand, _ = loaded
    text = path.read_text(encoding="utf-8")
    h = sinew.Hand.from_string(text, "my-hand")
    assert h.source == "my-hand"
    assert sinew.Hand.from_string(text).source == "<string>"
    assert h.name == hand.name and h.finger_names == hand.finger_names
    for name in hand.finger_names:
        np.testing.assert_array_equal(h[name].R, hand[name].R)
        np.testing.assert_array_equal(h[name].A, hand[name].A)
        np.testing.assert_array_equal(h[name].a, hand[name].a)


def test_crlf_and_bom(tmp_path):
    path = HANDS_DIR / "examples" / "planar_2dof.urdf"
    text = path.read_text(encoding="utf-8")
    ref = sinew.Hand.load(path)
    variant = tmp_path / "crlf.urdf"
    variant.write_bytes(b"\xef\xbb\xbf" + text.replace("\n", "\r\n").encode("utf-8"))
    h = sinew.Hand.load(variant)
    np.testing.assert_array_equal(h["finger"].R, ref["finger"].R)


def test_from_matrix():
    R = np.array([[0.010, -0.010, 0.0], [0.008, 0.008, -0.012]])
    f = sinew.Finger.from_matrix(R, 5.0, 100.0, name="planar")
    assert f.name == "planar"
    assert f.joints == ["q0", "q1"] and f.tendons == ["t0", "t1", "t2"]
    assert f.n == 2 and f.bounds == (5.0, 100.0)
    np.testing.assert_array_equal(f.R, R)
    np.testing.assert_allclose(f.W, null_vector(R), atol=1e-12)
    np.testing.assert_allclose(f.a / f.a.min(), [1.0, 1.0, 4.0 / 3.0], rtol=1e-9)
    assert f.tendon_stiffness == [None, None, None]
    assert f.tension_gauge is None
    W = np.array([1.0, 1.0, 1.0])
    g = sinew.Finger.from_matrix(R.tolist(), 5.0, 100.0, W=W)
    np.testing.assert_array_equal(g.W, W)
    np.testing.assert_allclose(g.R @ g.A, np.eye(2), atol=1e-9)
    np.testing.assert_allclose(g.W @ g.A, np.zeros(2), atol=1e-9)
    assert g.W @ g.a == pytest.approx(1.0)


@pytest.mark.parametrize(
    "R, f_min, f_max",
    [
        (np.array([[0.01, 0.01, -0.01], [0.02, 0.02, -0.02]]), 5.0, 100.0),  # rank-deficient
        (np.array([[0.01, 0.01, 0.0], [0.008, 0.008, 0.01]]), 5.0, 100.0),  # not controllable
        (np.array([[0.010, -0.010, 0.0], [0.008, 0.008, -0.012]]), 5.0, 6.0),  # eq. 9
        (np.array([[0.010, -0.010, 0.0], [0.008, 0.008, -0.012]]), -1.0, 100.0),  # f_min < 0
        (np.array([[0.010, -0.010, 0.0], [0.008, 0.008, -0.012]]), 5.0, float("nan")),
        (np.array([[0.01, -0.01, 0.0]]), 5.0, 100.0),  # 1 × 3: not n × (n + 1)
        (np.array([[1e-9, -1e-9]]), 5.0, 100.0),  # radii below a micrometre
    ],
)
def test_from_matrix_errors(R, f_min, f_max):
    with pytest.raises(sinew.ModelError) as info:
        sinew.Finger.from_matrix(R, f_min, f_max)
    assert isinstance(info.value, ValueError) and isinstance(info.value, sinew.SinewError)
    assert str(info.value)


# ---------------------------------------------------------------------------------------
# Broken files.


def _line_col(text: str, offset: int):
    """1-based (line, column in characters) of a character offset of text."""
    line = text.count("\n", 0, offset) + 1
    col = offset - (text.rfind("\n", 0, offset) + 1) + 1
    return line, col


def _check_against_cli(err: sinew.HandError, path_arg: str, cwd: Path):
    """str(err) is what `sinew check` prints on stderr; .problems what --json lists."""
    text = run_cli(["check", path_arg], cwd=cwd)
    assert text.returncode == 1
    assert str(err) == text.stderr.rstrip("\n")
    js = run_cli(["--json", "check", path_arg], cwd=cwd)
    assert js.returncode == 1
    report = json.loads(js.stdout)
    assert report["valid"] is False
    if err.problems:
        expected = [(p["file"], p["line"], p["column"], p["message"]) for p in report["problems"]]
        assert [tuple(p) for p in err.problems] == expected
    else:
        # The file could not be read: the CLI gives one problem without a position.
        assert [p["line"] for p in report["problems"]] == [None]
        assert report["problems"][0]["message"] == str(err)


def _load_error(path) -> sinew.HandError:
    with pytest.raises(sinew.HandError) as info:
        sinew.Hand.load(path)
    err = info.value
    assert isinstance(err, ValueError) and isinstance(err, sinew.SinewError)
    assert isinstance(err.problems, list)
    for p in err.problems:
        assert isinstance(p, tuple) and len(p) == 4
        assert isinstance(p[0], str) and isinstance(p[1], int) and isinstance(p[2], int)
        assert isinstance(p[3], str) and p[1] >= 1 and p[2] >= 1
    return err


@pytest.mark.parametrize("path", HANDS, ids=hand_id)
def test_unknown_attribute(path, tmp_path):
    text = path.read_text(encoding="utf-8")
    if "<sinew:route" not in text:
        pytest.skip("no <sinew:route> in this hand (its tendons run through guide sites)")
    offset = text.index('radius="', text.index("<sinew:route"))
    bad = text[:offset] + "radious" + text[offset + len("radius") :]
    target = tmp_path / "bad.urdf"
    target.write_text(bad, encoding="utf-8")
    err = _load_error(target)
    line, col = _line_col(bad, offset)
    elem_line, elem_col = _line_col(bad, bad.rindex("<", 0, offset))
    located = {(p[1], p[2]): p for p in err.problems}
    assert (line, col) in located, err.problems
    assert "radious" in located[(line, col)][3]
    # The route now lacks its radius: reported at the element.
    assert (elem_line, elem_col) in located, err.problems
    assert "radius" in located[(elem_line, elem_col)][3]
    assert all(p[0] == str(target) for p in err.problems)
    assert err.problems == sorted(err.problems, key=lambda p: (p[1], p[2]))
    assert str(err).splitlines() == [f"{p[0]}:{p[1]}:{p[2]}: error: {p[3]}" for p in err.problems]
    _check_against_cli(err, str(target), tmp_path)


def _mutated(tmp_path, mutate):
    text = (HANDS_DIR / "robonaut2" / "hand.urdf").read_text(encoding="utf-8")
    bad, offset = mutate(text)
    target = tmp_path / "broken.urdf"
    target.write_text(bad, encoding="utf-8")
    return target, bad, offset


def _mismatched_end_tag(text):
    offset = text.index("</sinew:tendon>")
    return text[:offset] + "</sinew:tendom>" + text[offset + len("</sinew:tendon>") :], offset


def _doubled_equals(text):
    offset = text.index('<sinew:tendon name="') + len("<sinew:tendon name")
    return text[:offset] + "=" + text[offset:], offset + 1  # reported at the second '='


def _bad_number(text):
    start = text.index('radius="', text.index("<sinew:route"))
    value_end = text.index('"', start + len('radius="'))
    return text[: start + len('radius="')] + "abc" + text[value_end:], start


def _nan_bound(text):
    start = text.index('max="', text.index("<sinew:tension"))
    value_end = text.index('"', start + len('max="'))
    return text[: start + len('max="')] + "NaN" + text[value_end:], start


@pytest.mark.parametrize(
    "mutate, word",
    [
        (_mismatched_end_tag, "malformed XML"),
        (_doubled_equals, "malformed XML"),
        (_bad_number, "abc"),
        (_nan_bound, "NaN"),
    ],
    ids=["mismatched-end-tag", "doubled-equals", "bad-number", "nan-bound"],
)
def test_located_fault(tmp_path, mutate, word):
    target, bad, offset = _mutated(tmp_path, mutate)
    err = _load_error(target)
    line, col = _line_col(bad, offset)
    assert (str(target), line, col) in [p[:3] for p in err.problems], err.problems
    hit = [p for p in err.problems if p[1:3] == (line, col)][0]
    assert word in hit[3]
    _check_against_cli(err, str(target), tmp_path)


def test_from_string_error_matches_cli(tmp_path):
    _, bad, offset = _mutated(tmp_path, _mismatched_end_tag)
    (tmp_path / "named.urdf").write_text(bad, encoding="utf-8")
    with pytest.raises(sinew.HandError) as info:
        sinew.Hand.from_string(bad, "named.urdf")
    err = info.value
    assert err.problems and all(p[0] == "named.urdf" for p in err.problems)
    assert err.problems[0][1:3] == _line_col(bad, offset)
    _check_against_cli(err, "named.urdf", tmp_path)
    with pytest.raises(sinew.HandError) as info:
        sinew.Hand.from_string(bad)
    assert all(p[0] == "<string>" for p in info.value.problems)


def test_truncated_file(tmp_path):
    text = (HANDS_DIR / "examples" / "planar_2dof.urdf").read_text(encoding="utf-8")
    target = tmp_path / "truncated.urdf"
    target.write_text(text[: len(text) // 2], encoding="utf-8")
    err = _load_error(target)
    assert err.problems
    _check_against_cli(err, str(target), tmp_path)


def test_several_problems_all_reported(tmp_path):
    text = (HANDS_DIR / "examples" / "planar_2dof.urdf").read_text(encoding="utf-8")
    assert text.count('radius="0.01"') == 1 and text.count('radius="-0.012"') == 1
    bad = text.replace('radius="0.01"', 'radius="oops"').replace('radius="-0.012"', 'radius="oops"')
    bad = bad.replace('min="5.0"', 'min="-5.0"')
    target = tmp_path / "several.urdf"
    target.write_text(bad, encoding="utf-8")
    err = _load_error(target)
    expected = [_line_col(bad, m.start()) for m in re.finditer(r'radius="oops"', bad)]
    assert len(expected) == 2
    got = [p[1:3] for p in err.problems]
    for pos in expected:
        assert pos in got, err.problems
    _check_against_cli(err, str(target), tmp_path)


def test_missing_file(tmp_path):
    target = tmp_path / "does-not-exist.urdf"
    err = _load_error(target)
    assert err.problems == []
    assert str(target) in str(err)
    _check_against_cli(err, str(target), tmp_path)


def test_directory_is_refused(tmp_path):
    err = _load_error(tmp_path)
    assert err.problems == []
    _check_against_cli(err, str(tmp_path), tmp_path)


def test_not_utf8(tmp_path):
    text = (HANDS_DIR / "examples" / "planar_2dof.urdf").read_bytes()
    target = tmp_path / "latin1.urdf"
    target.write_bytes(text[:200] + b"\xff\xfe" + text[200:])
    err = _load_error(target)
    assert err.problems == []
    _check_against_cli(err, str(target), tmp_path)


def test_error_is_a_value_error_when_caught_generically(tmp_path):
    target = tmp_path / "empty.urdf"
    target.write_text("", encoding="utf-8")
    with pytest.raises(ValueError):
        sinew.Hand.load(target)
    with pytest.raises(sinew.SinewError):
        sinew.Hand.from_string("<robot")
