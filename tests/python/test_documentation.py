"""The FMUs' documentation/ folders: the licence texts of every crate compiled into each library
(documentation/licenses/, written by the `packaging` crate at build time) and UavFormation's
figure on index.html."""

import json
import re
import subprocess
import zipfile
from pathlib import Path

import pytest
from fmpy import read_model_description

from conftest import REPO_ROOT

MOVING_TARGET = REPO_ROOT / "target" / "fmu" / "MovingTarget.fmu"


def cargo_tree(package):
    """(name, version) of every crate `cargo tree -e normal -p PACKAGE --features fmu` lists: the
    library's normal dependency graph as cargo resolves it for this machine."""
    out = subprocess.run(["cargo", "tree", "-q", "-e", "normal", "-p", package, "--features", "fmu",
                          "--prefix", "none"], cwd=REPO_ROOT, capture_output=True, text=True, check=True).stdout
    return {tuple(m.groups()) for m in re.finditer(r"^(\S+) v(\S+)", out, re.MULTILINE)}


@pytest.fixture(scope="module")
def package_dirs():
    """(name, version) -> the package's folder (the cargo registry's copy, or the workspace's)."""
    out = subprocess.run(["cargo", "metadata", "--format-version", "1"], cwd=REPO_ROOT, capture_output=True,
                         text=True, check=True).stdout
    return {(p["name"], p["version"]): Path(p["manifest_path"]).parent for p in json.loads(out)["packages"]}


@pytest.mark.parametrize("package", ["uav_formation", "moving_target"])
def test_every_crate_of_the_library_has_its_licence(fmu_path, package_dirs, package):
    fmu = fmu_path if package == "uav_formation" else MOVING_TARGET
    with zipfile.ZipFile(fmu) as z:
        names = set(z.namelist())
        index = z.read("documentation/licenses/license.txt").decode()
        files = {n: z.read(n) for n in names if n.startswith("documentation/licenses/")}
    # The entry point (FMI 3.0's documentation/licenses/license.txt) starts with the FMU's own
    # licence, as its modelDescription.xml states it.
    md = read_model_description(str(fmu))
    assert index.startswith(f"{md.modelName}: licence information\n\n{md.modelName} is licensed under {md.license}. "
                            f"{md.copyright}.\n"), index[:300]
    crates = cargo_tree(package)
    assert len(crates) > 10 and (package, "0.1.0") in crates
    # Each crate's entry: "name version (source)", its SPDX expression, then its files or a note.
    entries = dict(re.findall(r"^(\S+ \S+) \(.*\)\n((?:  .*\n)+)", index, re.MULTILINE))
    assert set(entries) == {f"{n} {v}" for n, v in crates}, "the index lists exactly the crates of cargo tree"
    for name, version in crates:
        body = entries[f"{name} {version}"]
        assert body.startswith("  licence: "), body
        listed = re.findall(r"^  (\S+/\S+)$", body, re.MULTILINE)
        if listed:
            for path in listed:
                data = files[f"documentation/licenses/{path}"]
                assert path.startswith(f"{name}-{version}/"), path
                # The file as the package publishes it (typenum's LICENSE is one line, its SPDX
                # expression, next to its LICENSE-MIT and LICENSE-APACHE).
                assert data == (package_dirs[(name, version)] / path.split("/", 1)[1]).read_bytes(), path
        else:
            assert "no licence file in the package" in body, (name, body)
    assert len(files) == 1 + sum(len(re.findall(r"^  \S+/\S+$", b, re.MULTILINE)) for b in entries.values()), \
        "no file that the index does not list"


def test_licence_texts_of_serde_and_nalgebra(fmu_path):
    with zipfile.ZipFile(fmu_path) as z:
        names = z.namelist()

        def text(prefix, file):
            [name] = [n for n in names if re.fullmatch(rf"documentation/licenses/{prefix}-[0-9.]+/{file}", n)]
            return z.read(name).decode()

        assert "Permission is hereby granted, free of charge" in text("serde", "LICENSE-MIT")
        assert "Apache License" in text("serde", "LICENSE-APACHE")
        assert "Apache License" in text("nalgebra", "LICENSE")


def test_the_documentation_page_shows_the_figure(fmu_path):
    with zipfile.ZipFile(fmu_path) as z:
        html = z.read("documentation/index.html").decode()
        [src] = re.findall(r'<figure><img src="([^"]+)"', html)
        png = z.read(f"documentation/{src}")
        assert png == (REPO_ROOT / "docs" / "figures" / src).read_bytes(), "the committed figure, as it is"
        assert '<a href="licenses/license.txt">' in html
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 20_000
    with zipfile.ZipFile(MOVING_TARGET) as z:
        assert "<figure>" not in z.read("documentation/index.html").decode(), "MovingTarget has no figure"
