"""The Integer choices of an FMU of this project (uav_model, topology, adaptation, sigmoid, gusts,
motion), read from the FMU's own modelDescription.xml, so that every tool accepts a choice by
name or by code in the same way.

Each choice is an Integer variable whose declared Integer type lists its codes in its
description, e.g. ``<SimpleType name="Topology" description="1 = chain, 2 = ring">``.
"""

from __future__ import annotations

import re
import zipfile
import xml.etree.ElementTree as ET
from pathlib import Path


def choice_codes(fmu: str | Path) -> dict[str, dict[str, int]]:
    """{variable name: {item name: code}} for every choice variable of the FMU."""
    with zipfile.ZipFile(fmu) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    types = {}
    for t in root.iter("SimpleType"):
        items = re.findall(r"(-?\d+) = (\w+)", t.get("description", ""))
        if items and t.find("Integer") is not None:
            types[t.get("name")] = {name: int(code) for code, name in items}
    out = {}
    for v in root.iter("ScalarVariable"):
        integer = v.find("Integer")
        if integer is not None and integer.get("declaredType") in types:
            out[v.get("name")] = types[integer.get("declaredType")]
    return out


def parse_choice(codes: dict[str, dict[str, int]], variable: str, text: str | int) -> int:
    """The code of ``text`` (a name such as "kinematic" or a code such as "1") for ``variable``."""
    items = codes[variable]
    if isinstance(text, int) or str(text).lstrip("-").isdigit():
        code = int(text)
        if code not in items.values():
            raise ValueError(f"{variable} = {code}: not one of {format_items(items)}")
        return code
    if text not in items:
        raise ValueError(f"{variable} = {text!r}: not one of {format_items(items)}")
    return items[text]


def format_items(items: dict[str, int]) -> str:
    return ", ".join(f"{code} = {name}" for name, code in sorted(items.items(), key=lambda kv: kv[1]))
