"""Draws docs/figures/guided-3dof-paths.png: the tendon paths of hands/examples/guided_3dof.urdf
at two postures (a planar finger: every joint turns about +y, so x-z is the plane of motion).

Run from the repository's top folder: python docs/figures/guided_paths.py (numpy, matplotlib).
It reads the joint origins and the sites from the file; the moment arms printed in the legend
are sinew's (Finger.R_at), when the sinew package is installed.
"""
import xml.etree.ElementTree as ET

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

HAND = "hands/examples/guided_3dof.urdf"
NS = "{urn:sinew:tendon:1}"
root = ET.parse(HAND).getroot()
joints = [j for j in root.findall("joint") if j.get("type") == "revolute"]
child = {j.find("child").get("link"): j for j in joints}


def roty(t):
    c, s = np.cos(t), np.sin(t)
    return np.array([[c, s], [-s, c]])  # on (x, z): rotation about +y


def pose(link, q):
    """(origin, rotation) of `link` in the palm frame, q by joint name."""
    if link not in child:
        return np.zeros(2), np.eye(2)
    j = child[link]
    o_p, r_p = pose(j.find("parent").get("link"), q)
    xyz = [float(v) for v in j.find("origin").get("xyz").split()]
    o = o_p + r_p @ np.array([xyz[0], xyz[2]])
    return o, r_p @ roty(q[j.get("name")])


def path(tendon, q):
    pts = []
    for s in tendon.findall(NS + "site"):
        xyz = [float(v) for v in s.get("xyz").split()]
        o, r = pose(s.get("link"), q)
        pts.append(o + r @ np.array([xyz[0], xyz[2]]))
    return np.array(pts)


tendons = root.find(NS + "finger").findall(NS + "tendon")
postures = [
    ("q = 0 (extended)", {"mcp": 0.0, "pip": 0.0, "dip": 0.0}),
    ("q = (0.6, 0.8, 0.6) rad (flexed)", {"mcp": 0.6, "pip": 0.8, "dip": 0.6}),
]
try:
    import sinew

    finger = sinew.Hand.load(HAND).fingers[0]
except Exception:  # the figure does not need the package
    finger = None

fig, axes = plt.subplots(1, 2, figsize=(10, 5.2))
colours = ["tab:blue", "tab:orange", "tab:green", "tab:red"]
for ax, (title, q) in zip(axes, postures):
    # The links as bars from joint to joint (the tip 22 mm past dip).
    chain = [np.zeros(2)]
    for link, length in [("proximal", 0.045), ("medial", 0.030), ("distal", 0.022)]:
        o, r = pose(link, q)
        chain.append(o + r @ np.array([0.0, length]))
        ax.plot(*(1000 * o), "ko", ms=5)
    chain = 1000 * np.array(chain)
    ax.plot(chain[:, 0], chain[:, 1], "-", color="0.75", lw=9, solid_capstyle="round", zorder=0)
    arms = finger.R_at(np.array(list(q.values()))) if finger is not None else None
    for k, (t, c) in enumerate(zip(tendons, colours)):
        p = 1000 * path(t, q)
        label = t.get("name")
        if arms is not None:
            label += " (" + ", ".join(f"{1000 * r:+.1f}" for r in arms[:, k]) + " mm)"
        ax.plot(p[:, 0], p[:, 1], "-o", color=c, ms=3, lw=1.5, label=label)
    ax.set_title(title)
    ax.set_xlabel("x, mm (palmar side +)")
    ax.set_ylabel("z, mm (along the finger)")
    ax.set_aspect("equal")
    ax.set_xlim(-25, 75)
    ax.set_ylim(-20, 105)
    ax.grid(alpha=0.3)
    ax.legend(loc="lower right", fontsize=8, title="tendon (arms on mcp, pip, dip)", title_fontsize=8)
fig.suptitle("guided_3dof: tendon paths through their guide sites (dots), joints (black)")
fig.tight_layout()
fig.savefig("docs/figures/guided-3dof-paths.png", dpi=110)
