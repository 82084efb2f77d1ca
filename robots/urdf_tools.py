"""Small URDF rewrites for robots taken from other packages."""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET

from .errors import UrdfError


def prune_subtree(urdf_text: str, joint: str) -> str:
    """Remove ``joint``, its child link and everything below it from a URDF.

    Used to cut a full humanoid down to its legs (e.g. Talos's torso).
    """
    root = ET.fromstring(urdf_text)
    joints = {j.get("name"): j for j in root.findall("joint")}
    if joint not in joints:
        raise UrdfError(root.get("name", "?"), f"no joint {joint!r} to prune")
    children: dict[str, list[ET.Element]] = {}
    for j in joints.values():
        children.setdefault(j.find("parent").get("link"), []).append(j)
    doomed_links: set[str] = set()
    stack = [joints[joint]]
    while stack:
        j = stack.pop()
        root.remove(j)
        link = j.find("child").get("link")
        doomed_links.add(link)
        stack.extend(children.get(link, []))
    for link in root.findall("link"):
        if link.get("name") in doomed_links:
            root.remove(link)
    for tag in ("transmission", "gazebo"):
        for el in root.findall(tag):
            root.remove(el)
    return ET.tostring(root, encoding="unicode")


def replace_collision(urdf_text: str, link: str, size: tuple[float, float, float],
                      center: tuple[float, float, float]) -> str:
    """Give ``link`` one box collision of ``size`` centred at ``center`` (link frame).

    Every collision the link had is removed; its visuals stay.
    """
    root = ET.fromstring(urdf_text)
    found = [el for el in root.findall("link") if el.get("name") == link]
    if not found:
        raise UrdfError(root.get("name", "?"), f"no link {link!r} to give a box collision")
    element = found[0]
    for collision in element.findall("collision"):
        element.remove(collision)
    collision = ET.SubElement(element, "collision")
    ET.SubElement(collision, "origin", xyz=" ".join(f"{v:.6g}" for v in center), rpy="0 0 0")
    ET.SubElement(ET.SubElement(collision, "geometry"), "box", size=" ".join(f"{v:.6g}" for v in size))
    return ET.tostring(root, encoding="unicode")


def resolve_packages(urdf_text: str, package_dirs: dict[str, str]) -> str:
    """Replace ``package://NAME/`` prefixes by absolute directories."""
    for name, directory in package_dirs.items():
        urdf_text = urdf_text.replace(f"package://{name}/", os.path.join(directory, ""))
    return urdf_text


def strip_massless_fixed_links(urdf_text: str) -> str:
    """Remove leaf links without mass that hang on fixed joints (frames only).

    Pinocchio turns such links into frames; a physics engine would simulate
    them as extra bodies (pybullet: a third of the step time for HURON's sole
    corners and sensor frames). Repeated until no such leaf is left.
    """
    root = ET.fromstring(urdf_text)
    while True:
        parents = {j.find("parent").get("link") for j in root.findall("joint")}
        links = {link.get("name"): link for link in root.findall("link")}
        doomed = []
        for joint in root.findall("joint"):
            child = joint.find("child").get("link")
            if joint.get("type") != "fixed" or child in parents:
                continue
            inertial = links[child].find("inertial")
            mass = inertial.find("mass") if inertial is not None else None
            if inertial is None or (mass is not None and float(mass.get("value", "0")) == 0.0):
                doomed.append((joint, links[child]))
        if not doomed:
            return ET.tostring(root, encoding="unicode")
        for joint, link in doomed:
            root.remove(joint)
            root.remove(link)
