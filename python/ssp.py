"""Write fmu/FlexibleJointLoop.ssp: the controller and plant FMUs as one SSP 1.0 system.

The archive holds ``SystemStructure.ssd`` and the two FMUs under ``resources/``:

    plant.x[1..4] -> controller.x[1..4]      controller.u -> plant.u

The controller's trajectory inputs ``qd``, ``qd_d1`` .. ``qd_d4`` are declared but left
unconnected (SSP has no signal source of its own), so the system is the regulation case:
qd = 0 from the plant's default start at rest at pi/6 — the closed-loop FMU
``FlexibleJointMrac`` with ``trajectory = 1``. The default experiment (0 .. 10 s) carries the
Open Simulation Platform annotation of a fixed-step master at 1 ms, which libcosim's SSP loader
reads; other SSP tools ignore it and use their own step.

Connectors are read from each FMU's modelDescription.xml (inputs and outputs, Real only), so
the SSD cannot disagree with the FMUs it names. Standard library only: ``cargo fmu`` runs it
right after packing the FMUs.

    python3 python/ssp.py [--fmu-dir fmu] [--out fmu/FlexibleJointLoop.ssp] [--step 1e-3]
"""

from __future__ import annotations

import argparse
import sys
import zipfile
from pathlib import Path
from xml.etree import ElementTree as ET
from xml.sax.saxutils import quoteattr

SSD_NS = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC_NS = "http://ssp-standard.org/SSP1/SystemStructureCommon"
OSP_NS = "http://opensimulationplatform.com/SSP/OSPAnnotations"

#: (SSP component name, FMU model identifier)
COMPONENTS = (("controller", "TsFuzzyMrac"), ("plant", "FlexibleJoint"))
#: (start element, start connector, end element, end connector)
CONNECTIONS = tuple(("plant", f"x[{i}]", "controller", f"x[{i}]") for i in range(1, 5)) + (
    ("controller", "u", "plant", "u"),
)
STOP_TIME = 10.0
# A fixed date keeps the archive byte-for-byte reproducible (zip entries carry a timestamp).
ZIP_DATE = (2026, 1, 1, 0, 0, 0)


def connectors(fmu: Path) -> list[tuple[str, str]]:
    """(name, kind) of every Real input and output of the FMU, in modelDescription order."""
    with zipfile.ZipFile(fmu) as z:
        root = ET.fromstring(z.read("modelDescription.xml"))
    out = []
    for sv in root.iter("ScalarVariable"):
        causality = sv.get("causality", "local")
        if causality in ("input", "output") and sv.find("Real") is not None:
            out.append((sv.get("name"), causality))
    return out


def ssd_xml(ports: dict[str, list[tuple[str, str]]], step: float, stop_time: float) -> str:
    """The SystemStructure.ssd text for the given component connectors."""
    q = quoteattr
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<ssd:SystemStructureDescription xmlns:ssd="{SSD_NS}" xmlns:ssc="{SSC_NS}"'
        f' xmlns:osp="{OSP_NS}" version="1.0" name="FlexibleJointLoop"'
        ' generationTool="tsfuzzy_fmu python/ssp.py" license="MIT">',
        '  <ssd:System name="FlexibleJointLoop" description="adaptive TS-fuzzy MRAC (TsFuzzyMrac)'
        ' closing the loop around the flexible-joint arm (FlexibleJoint); qd inputs unconnected'
        ' = regulation to 0">',
        "    <ssd:Elements>",
    ]
    for name, ident in COMPONENTS:
        lines.append(f'      <ssd:Component name={q(name)} type="application/x-fmu-sharedlibrary"'
                     f' source="resources/{ident}.fmu">')
        lines.append("        <ssd:Connectors>")
        for conn, kind in ports[name]:
            lines.append(f'          <ssd:Connector name={q(conn)} kind="{kind}"><ssc:Real/>'
                         "</ssd:Connector>")
        lines.append("        </ssd:Connectors>")
        lines.append("      </ssd:Component>")
    lines.append("    </ssd:Elements>")
    lines.append("    <ssd:Connections>")
    for se, sc, ee, ec in CONNECTIONS:
        lines.append(f"      <ssd:Connection startElement={q(se)} startConnector={q(sc)}"
                     f" endElement={q(ee)} endConnector={q(ec)}/>")
    lines += [
        "    </ssd:Connections>",
        "  </ssd:System>",
        f'  <ssd:DefaultExperiment startTime="0" stopTime="{stop_time!r}">',
        "    <ssd:Annotations>",
        '      <ssc:Annotation type="com.opensimulationplatform">',
        f'        <osp:Algorithm><osp:FixedStepAlgorithm baseStepSize="{step!r}"/></osp:Algorithm>',
        "      </ssc:Annotation>",
        "    </ssd:Annotations>",
        "  </ssd:DefaultExperiment>",
        "</ssd:SystemStructureDescription>",
        "",
    ]
    return "\n".join(lines)


def build(fmu_dir: Path, out: Path, step: float = 1e-3, stop_time: float = STOP_TIME) -> Path:
    fmus = {name: fmu_dir / f"{ident}.fmu" for name, ident in COMPONENTS}
    for path in fmus.values():
        if not path.is_file():
            raise FileNotFoundError(f"{path} not found: run `cargo fmu` first")
    ports = {name: connectors(path) for name, path in fmus.items()}
    for se, sc, ee, ec in CONNECTIONS:
        if (sc, "output") not in ports[se] or (ec, "input") not in ports[ee]:
            raise ValueError(f"connection {se}.{sc} -> {ee}.{ec} does not match the FMUs")
    tmp = out.with_suffix(".ssp.tmp")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        entries = [("SystemStructure.ssd", ssd_xml(ports, step, stop_time).encode())]
        entries += [(f"resources/{fmus[n].name}", fmus[n].read_bytes()) for n, _ in COMPONENTS]
        for name, data in entries:
            z.writestr(zipfile.ZipInfo(name, ZIP_DATE), data, zipfile.ZIP_DEFLATED)
    tmp.replace(out)
    return out


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    root = Path(__file__).resolve().parents[1]
    ap.add_argument("--fmu-dir", type=Path, default=root / "fmu")
    ap.add_argument("--out", type=Path, default=None)
    ap.add_argument("--step", type=float, default=1e-3, help="libcosim base step [s]")
    a = ap.parse_args(argv)
    out = a.out or a.fmu_dir / "FlexibleJointLoop.ssp"
    try:
        print(f"wrote {build(a.fmu_dir, out, a.step)}")
    except (OSError, ValueError, zipfile.BadZipFile, ET.ParseError) as exc:
        print(f"ssp.py: {exc}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
