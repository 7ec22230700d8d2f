"""The shipped hand files, read independently of sinew (xml.etree), for the tests to compare
against: fingers, joints, tendons, R from the routes, W, bounds, tendon stiffness and the URDF
joint limits; plus P⁻¹ = [A a] computed with numpy."""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path
from typing import Dict, List, Optional, Tuple

import numpy as np

ROOT = Path(__file__).resolve().parents[3]
HANDS_DIR = ROOT / "hands"
SINEW_NS = "urn:sinew:tendon:1"
#: Tendon stiffness the simulator assumes when a hand file gives none, N/m
#: (`sinew_sim::tendon::DEFAULT_STIFFNESS`, docs/simulation.md).
DEFAULT_TENDON_STIFFNESS = 20_000.0
#: Conduit static friction coefficient and wrap angle the simulator assumes when a hand file
#: gives none (`sinew_sim::conduit::DEFAULT_STATIC`, `DEFAULT_WRAP_ANGLE`, docs/simulation.md).
DEFAULT_CONDUIT_STATIC = 0.10
DEFAULT_WRAP_ANGLE = np.pi / 2


def hand_files() -> List[Path]:
    return sorted(HANDS_DIR.glob("**/*.urdf"))


def hand_id(path: Path) -> str:
    return path.relative_to(HANDS_DIR).as_posix()


@dataclass
class FileFinger:
    name: str
    joints: List[str]
    tendons: List[str]
    R: np.ndarray
    W: Optional[np.ndarray]
    f_min: float
    f_max: float
    stiffness: List[Optional[float]]
    #: The finger's tension_gauge attribute, None when absent.
    tension_gauge: Optional[str] = None
    #: Per tendon (conduit_friction, wrap_angle) as written, None when absent.
    conduits: List[Tuple[Optional[float], Optional[float]]] = field(default_factory=list)
    #: Per tendon: whether it runs through guide sites (<sinew:site>). Then R above holds only
    #: the pulley radii R⁰, and the finger's R depends on the posture.
    sites: List[bool] = field(default_factory=list)

    @property
    def guided(self) -> bool:
        return any(self.sites)

    def with_site_arms(self, finger) -> "FileFinger":
        """For a guided finger: this finger with R = R⁰ − ∂l/∂q at sinew's reference posture,
        ∂l/∂q the central difference of sinew's site-path lengths (``Finger.tendon_lengths``),
        so that the file's pulley radii and sinew's lengths are checked against sinew's R.
        Unchanged for a finger without sites."""
        if not self.guided:
            return self
        q0 = np.asarray(finger.reference_posture, dtype=float)
        R = self.R.copy()

        def central(i: int, h: float) -> np.ndarray:
            e = np.zeros(len(self.joints))
            e[i] = h
            return (finger.tendon_lengths(q0 + e) - finger.tendon_lengths(q0 - e)) / (2 * h)

        for i in range(len(self.joints)):
            # Richardson's extrapolation of two central differences: O(h⁴), ≈ 1e-14 m here.
            h = 1e-3
            R[i] -= (4.0 * central(i, h / 2) - central(i, h)) / 3.0
        out = FileFinger(**{k: getattr(self, k) for k in self.__dataclass_fields__})
        out.R = R
        return out

    def conduit_ratio(self) -> np.ndarray:
        """Per tendon e^{μ_s Θ}, with the simulator's defaults for what the file leaves out."""
        return np.array(
            [
                np.exp((DEFAULT_CONDUIT_STATIC if mu is None else mu) * (DEFAULT_WRAP_ANGLE if th is None else th))
                for mu, th in self.conduits
            ]
        )


@dataclass
class FileHand:
    name: str
    fingers: List[FileFinger]
    limits: Dict[str, Tuple[float, float]] = field(default_factory=dict)


def _q(tag: str) -> str:
    return f"{{{SINEW_NS}}}{tag}"


def parse_hand(path: Path) -> FileHand:
    root = ET.parse(path).getroot()
    limits = {}
    for joint in root.findall("joint"):
        lim = joint.find("limit")
        if lim is not None and "lower" in lim.attrib and "upper" in lim.attrib:
            limits[joint.get("name")] = (float(lim.get("lower")), float(lim.get("upper")))
    fingers = []
    for f in root.findall(_q("finger")):
        joints = f.get("joints").split()
        tendons = f.findall(_q("tendon"))
        R = np.zeros((len(joints), len(tendons)))
        for k, t in enumerate(tendons):
            for route in t.findall(_q("route")):
                R[joints.index(route.get("joint")), k] = float(route.get("radius"))
        internal = f.find(_q("internal"))
        W = None if internal is None else np.array([float(w) for w in internal.get("weights").split()])
        tension = f.find(_q("tension"))
        fingers.append(
            FileFinger(
                name=f.get("name"),
                joints=joints,
                tendons=[t.get("name") for t in tendons],
                R=R,
                W=W,
                f_min=float(tension.get("min")),
                f_max=float(tension.get("max")),
                stiffness=[None if t.get("stiffness") is None else float(t.get("stiffness")) for t in tendons],
                tension_gauge=f.get("tension_gauge"),
                conduits=[
                    tuple(None if t.get(k) is None else float(t.get(k)) for k in ("conduit_friction", "wrap_angle"))
                    for t in tendons
                ],
                sites=[t.find(_q("site")) is not None for t in tendons],
            )
        )
    return FileHand(name=root.get("name"), fingers=fingers, limits=limits)


def null_vector(R: np.ndarray) -> np.ndarray:
    """The positive unit null vector of R (n × (n+1), rank n)."""
    _, _, vt = np.linalg.svd(R)
    v = vt[-1]
    return v if v.sum() > 0 else -v


def p_inverse(R: np.ndarray, W: Optional[np.ndarray]) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(W, A, a) with P⁻¹ = [A a] for P = [R; W] (W defaults to the positive unit null vector)."""
    if W is None:
        W = null_vector(R)
    P = np.vstack([R, W])
    inv = np.linalg.inv(P)
    n = R.shape[0]
    return W, inv[:, :n], inv[:, n]
