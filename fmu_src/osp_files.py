"""Foreign-host files of the coupled Vessel + TetherCage system (issue 5), written next to
the FMUs by ``python -m fmu_src.build``:

* ``TetherCage_OspModelDescription.xml``, ``Vessel_OspModelDescription.xml`` — OSP-IS
  (Open Simulation Platform Interface Specification 1.0) units and variable groups: the
  sheave as a ``LinearMechanicalPort`` of a ``Force`` (the tether tension) and a
  ``LinearVelocity`` (the sheave's heave velocity), plus the sheave's position;
* ``OspSystemStructure.xml`` — the coupled system for libcosim (``cosim`` /
  libcosimpy ``CosimExecution.from_osp_config_file``): the four one-to-one connections of
  ``harness.runs.coupling.CONNECTIONS``, a fixed-step base step size and TetherCage's
  ``ship.use_acceleration_input = true``;
* ``TetherVessel.ssp`` — an SSP 1.0 package of the same system (``SystemStructure.ssd`` +
  both FMUs in ``resources/``). The initial values are ParameterBindings that all carry
  one ParameterSet name, :data:`PARAMETER_SET`: ecos (``ecos simulate``) applies the
  sets of one name to every component, and only when asked (``--parameterSet
  initialValues``). The base step is in the DefaultExperiment as the OSP annotation
  ``osp:FixedStepAlgorithm baseStepSize`` (what libcosim's SSP loader reads; ecos takes
  ``--stepSize`` from its command line and ignores it).

The connections are plain variable connections (not variable-group connections), so a
host that ignores the OSP-IS metadata still couples the system the same way.
"""
from __future__ import annotations

import zipfile
from pathlib import Path
from xml.sax.saxutils import quoteattr

MD_NS = "https://open-simulation-platform.com/OspModelDescription/1.0.0"
SS_NS = "http://opensimulationplatform.com/MSMI/OSPSystemStructure"
BASE_STEP = 0.02
INSTANCES = {"vessel": "Vessel", "tether": "TetherCage"}
# (from instance, variable, to instance, variable): harness.runs.coupling.CONNECTIONS
CONNECTIONS = (("vessel", "aframe.heave", "tether", "ship.heave"),
               ("vessel", "aframe.heave_velocity", "tether", "ship.heave_velocity"),
               ("vessel", "aframe.heave_acceleration", "tether", "ship.heave_acceleration"),
               ("tether", "tension.top", "vessel", "aframe.tether_tension"))
GROUPED = {("aframe.heave_velocity", "ship.heave_velocity"), ("tension.top", "aframe.tether_tension")}
INITIAL_VALUES = {"tether": {"ship.use_acceleration_input": ("Boolean", "true")}}
# The ParameterSet name of every component's initial values in the SSD: one name for the
# system, since ecos groups the sets by name and applies one name (``--parameterSet``).
PARAMETER_SET = "initialValues"
OSP_SSP_NS = "http://opensimulationplatform.com/SSP/OSPAnnotations"

# name: (kg, m, s) exponents
UNITS = {"N": (1, 1, -2), "m": (0, 1, 0), "m/s": (0, 1, -1), "m/s2": (0, 1, -2)}
# FMU: (port force variable, velocity variable, position variable)
PORTS = {"TetherCage": ("tension.top", "ship.heave_velocity", "ship.heave"),
         "Vessel": ("aframe.tether_tension", "aframe.heave_velocity", "aframe.heave")}


def model_description(fmu_name: str) -> str:
    force, velocity, position = PORTS[fmu_name]
    units = "\n".join(f'    <Unit name="{name}">\n      <BaseUnit kg="{kg}" m="{m}" s="{s}"/>\n    </Unit>'
                      for name, (kg, m, s) in UNITS.items())
    return f"""<?xml version="1.0" encoding="utf-8"?>
<OspModelDescription xmlns="{MD_NS}" version="1.0">
  <UnitDefinitions>
{units}
  </UnitDefinitions>
  <VariableGroups>
    <LinearMechanicalPort name="sheave">
      <Force name="sheave.tension">
        <Variable ref="{force}" unit="N"/>
      </Force>
      <LinearVelocity name="sheave.heave_velocity">
        <Variable ref="{velocity}" unit="m/s"/>
      </LinearVelocity>
    </LinearMechanicalPort>
    <LinearDisplacement name="sheave.heave">
      <Variable ref="{position}" unit="m"/>
    </LinearDisplacement>
  </VariableGroups>
</OspModelDescription>
"""


def system_structure(step: float = BASE_STEP, source_dir: str | None = None, group_connections: bool = False) -> str:
    """OspSystemStructure.xml text; ``source_dir``: an absolute folder of the FMUs (default:
    next to the file); ``group_connections``: connect the sheave tension and velocity as
    one VariableGroupConnection of the LinearMechanicalPorts (needs the OSP-IS model
    descriptions next to the FMUs) instead of two VariableConnections."""
    prefix = Path(source_dir).resolve().as_uri() + "/" if source_dir else ""
    sims = []
    for instance, fmu in INSTANCES.items():
        values = INITIAL_VALUES.get(instance, {})
        inner = "".join(f"\n        <InitialValue variable={quoteattr(var)}><{kind} value=\"{value}\"/></InitialValue>"
                        for var, (kind, value) in values.items())
        body = f"\n      <InitialValues>{inner}\n      </InitialValues>\n    " if inner else ""
        sims.append(f'    <Simulator name="{instance}" source="{prefix}{fmu}.fmu" stepSize="{step!r}">{body}</Simulator>')
    conns = "\n".join(f'    <VariableConnection>\n      <Variable simulator="{a}" name="{va}"/>\n'
                      f'      <Variable simulator="{b}" name="{vb}"/>\n    </VariableConnection>'
                      for a, va, b, vb in CONNECTIONS
                      if not (group_connections and (va, vb) in GROUPED))
    if group_connections:
        conns += ('\n    <VariableGroupConnection>\n      <VariableGroup simulator="vessel" name="sheave"/>\n'
                  '      <VariableGroup simulator="tether" name="sheave"/>\n    </VariableGroupConnection>')
    sims_text = "\n".join(sims)
    return f"""<?xml version="1.0" encoding="utf-8"?>
<OspSystemStructure xmlns="{SS_NS}" version="0.1">
  <StartTime>0.0</StartTime>
  <BaseStepSize>{step!r}</BaseStepSize>
  <Algorithm>fixedStep</Algorithm>
  <Simulators>
{sims_text}
  </Simulators>
  <Connections>
{conns}
  </Connections>
</OspSystemStructure>
"""


def ssd(step: float = BASE_STEP, stop: float = 600.0, initial_values: dict | None = None) -> str:
    """SystemStructure.ssd text. ``initial_values``: {instance: {variable: (SSP type name
    "Real" | "Integer" | "Boolean" | "String", value text)}} (default
    :data:`INITIAL_VALUES`), written as each component's ParameterBinding in the
    ParameterSet :data:`PARAMETER_SET`."""
    initial_values = INITIAL_VALUES if initial_values is None else initial_values
    kinds = {}
    for a, va, b, vb in CONNECTIONS:
        kinds.setdefault(a, []).append((va, "output"))
        kinds.setdefault(b, []).append((vb, "input"))
    comps = []
    for instance, fmu in INSTANCES.items():
        conns = "\n".join(f'          <ssd:Connector name="{n}" kind="{k}"><ssc:Real/></ssd:Connector>'
                          for n, k in kinds[instance])
        params = ""
        values = initial_values.get(instance, {})
        if values:
            plist = "\n".join(f'                  <ssv:Parameter name="{n}"><ssv:{kind} value="{v}"/></ssv:Parameter>'
                              for n, (kind, v) in values.items())
            params = f"""
        <ssd:ParameterBindings>
          <ssd:ParameterBinding>
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="{PARAMETER_SET}">
                <ssv:Parameters>
{plist}
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
        </ssd:ParameterBindings>"""
        comps.append(f"""      <ssd:Component name="{instance}" type="application/x-fmu-sharedlibrary" source="resources/{fmu}.fmu">
        <ssd:Connectors>
{conns}
        </ssd:Connectors>{params}
      </ssd:Component>""")
    links = "\n".join(f'      <ssd:Connection startElement="{a}" startConnector="{va}" endElement="{b}" '
                      f'endConnector="{vb}"/>' for a, va, b, vb in CONNECTIONS)
    comps_text = "\n".join(comps)
    return f"""<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon"
    xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
    xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues"
    xmlns:osp="{OSP_SSP_NS}"
    version="1.0" name="TetherVessel">
  <ssd:System name="TetherVessel">
    <ssd:Elements>
{comps_text}
    </ssd:Elements>
    <ssd:Connections>
{links}
    </ssd:Connections>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0.0" stopTime="{stop!r}">
    <ssd:Annotations>
      <ssc:Annotation type="com.opensimulationplatform">
        <osp:Algorithm>
          <osp:FixedStepAlgorithm baseStepSize="{step!r}"/>
        </osp:Algorithm>
      </ssc:Annotation>
    </ssd:Annotations>
  </ssd:DefaultExperiment>
</ssd:SystemStructureDescription>
"""


def write_osp_files(dest: Path, step: float = BASE_STEP) -> list[Path]:
    """Write the OSP-IS model descriptions, OspSystemStructure.xml and TetherVessel.ssp
    into ``dest`` (which must hold Vessel.fmu and TetherCage.fmu). Returns the paths."""
    dest = Path(dest)
    written = []
    for name in PORTS:
        path = dest / f"{name}_OspModelDescription.xml"
        path.write_text(model_description(name))
        written.append(path)
    path = dest / "OspSystemStructure.xml"
    path.write_text(system_structure(step))
    written.append(path)
    written.append(write_ssp(dest / "TetherVessel.ssp", dest, step))
    return written


def write_ssp(path: Path, fmu_dir: Path, step: float = BASE_STEP, stop: float = 600.0,
              initial_values: dict | None = None) -> Path:
    """Write the SSP package ``path`` (atomically): :func:`ssd` + ``fmu_dir``'s Vessel.fmu
    and TetherCage.fmu in ``resources/``. Returns ``path``."""
    path, fmu_dir = Path(path), Path(fmu_dir)
    tmp = path.with_name(path.name + ".part")
    with zipfile.ZipFile(tmp, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", ssd(step, stop, initial_values))
        for fmu in INSTANCES.values():
            z.write(fmu_dir / f"{fmu}.fmu", f"resources/{fmu}.fmu")
    tmp.replace(path)
    return path
