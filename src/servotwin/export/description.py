"""modelDescription.xml (FMI 2.0 and 3.0) and FMI 3's buildDescription.xml of an FMU."""

import math
import xml.etree.ElementTree as ET

from ..base.units import registry

# FMI's BaseUnit exponents from pint's base units
BASE = {"kilogram": "kg", "meter": "m", "second": "s", "ampere": "A", "kelvin": "K",
        "mole": "mol", "candela": "cd", "radian": "rad"}
GENERATOR = "servotwin"


def model_description(fmi, name, identifier, token, description, variables, indicators,
                      sources, step, stop_time):
    """The modelDescription.xml text for FMI `fmi` (2 or 3)."""
    build = _fmi2 if fmi == 2 else _fmi3
    root = build(name, identifier, token, description, variables, indicators, sources,
                 step, stop_time)
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, "unicode") + "\n"


def build_description(identifier, sources):
    """FMI 3's sources/buildDescription.xml: the sources to compile, the include folder."""
    root = ET.Element("fmiBuildDescription", fmiVersion="3.0")
    config = ET.SubElement(root, "BuildConfiguration", modelIdentifier=identifier)
    files = ET.SubElement(config, "SourceFileSet", language="C99")
    for src in sources:
        ET.SubElement(files, "SourceFile", name=src)
    ET.SubElement(files, "IncludeDirectory", name=".")
    ET.indent(root)
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, "unicode") + "\n"


def _number(x):
    if math.isinf(x):
        return "INF" if x > 0 else "-INF"
    return repr(float(x))


def _identity(v):
    """What FMI 2 and 3 both say of a variable: name, reference, causality, variability."""
    attrs = {"name": v.name, "valueReference": str(v.vr), "description": v.description,
             "causality": v.causality, "variability": v.variability}
    if v.initial:
        attrs["initial"] = v.initial
    return attrs


def _quantity(v):
    """A real variable's unit, start and nominal value (FMI 2's <Real>, FMI 3's own)."""
    real = {}
    if v.unit:
        real["unit"] = v.unit
    if v.start is not None:
        real["start"] = _number(v.start)
    if v.nominal is not None:
        real["nominal"] = _number(v.nominal)
    return real


def _units(variables, extra=()):
    """<UnitDefinitions> for every unit the variables (and `extra`) use."""
    ureg = registry()
    defs = ET.Element("UnitDefinitions")
    for unit in sorted({v.unit for v in variables if v.unit} | set(extra)):
        q = ureg.Quantity(1.0, unit).to_base_units()
        element = ET.SubElement(defs, "Unit", name=unit)
        base = {BASE[k]: str(int(e)) for k, e in q.units._units.items()}
        if q.magnitude != 1.0:
            base["factor"] = repr(float(q.magnitude))
        ET.SubElement(element, "BaseUnit", base)
    return defs


def _fmi2(name, identifier, token, description, variables, indicators, sources, step,
          stop_time):
    root = ET.Element("fmiModelDescription", fmiVersion="2.0", modelName=name, guid=token,
                      description=description, generationTool=GENERATOR,
                      variableNamingConvention="structured",
                      numberOfEventIndicators=str(len(indicators)))
    for kind in ("ModelExchange", "CoSimulation"):
        attrs = {"modelIdentifier": identifier}
        if kind == "CoSimulation":
            attrs["canHandleVariableCommunicationStepSize"] = "true"
        element = ET.SubElement(root, kind, attrs)
        files = ET.SubElement(element, "SourceFiles")
        for src in sources:
            ET.SubElement(files, "File", name=src)
    root.append(_units(variables))
    ET.SubElement(root, "DefaultExperiment", startTime="0.0", stopTime=_number(stop_time),
                  stepSize=_number(step))
    mv = ET.SubElement(root, "ModelVariables")
    index = {}
    for k, v in enumerate(variables, start=1):
        index[v.vr] = k
        sv = ET.SubElement(mv, "ScalarVariable", _identity(v))
        real = _quantity(v)
        if v.derivative_of is not None:
            real["derivative"] = "0"  # filled below, once every index is known
        ET.SubElement(sv, "Real", real)
    for sv, v in zip(mv, variables):
        if v.derivative_of is not None:
            sv.find("Real").set("derivative", str(index[v.derivative_of]))
    ms = ET.SubElement(root, "ModelStructure")
    outputs = ET.SubElement(ms, "Outputs")
    derivatives = ET.SubElement(ms, "Derivatives")
    initial = ET.SubElement(ms, "InitialUnknowns")
    for v in variables:
        if v.causality == "output":
            ET.SubElement(outputs, "Unknown", index=str(index[v.vr]))
        if v.derivative_of is not None:
            ET.SubElement(derivatives, "Unknown", index=str(index[v.vr]))
        if v.initial == "calculated":
            ET.SubElement(initial, "Unknown", index=str(index[v.vr]))
    for element in (outputs, derivatives, initial):
        if len(element) == 0:
            ms.remove(element)
    return root


def _fmi3(name, identifier, token, description, variables, indicators, sources, step,
          stop_time):
    root = ET.Element("fmiModelDescription", fmiVersion="3.0", modelName=name,
                      instantiationToken=token, description=description,
                      generationTool=GENERATOR, variableNamingConvention="structured")
    ET.SubElement(root, "ModelExchange", modelIdentifier=identifier)
    cs = {"modelIdentifier": identifier, "canHandleVariableCommunicationStepSize": "true"}
    if step is not None and any(v.name == "h" for v in variables):
        cs["fixedInternalStepSize"] = _number(step)
    ET.SubElement(root, "CoSimulation", cs)
    root.append(_units(variables, extra=("s",)))  # the time's
    ET.SubElement(root, "DefaultExperiment", startTime="0.0", stopTime=_number(stop_time),
                  stepSize=_number(step))
    mv = ET.SubElement(root, "ModelVariables")
    ET.SubElement(mv, "Float64", name="time", valueReference="999",
                  causality="independent", variability="continuous",
                  description="simulation time", unit="s")
    for v in variables:
        attrs = {**_identity(v), **_quantity(v)}
        if v.derivative_of is not None:
            attrs["derivative"] = str(v.derivative_of)
        ET.SubElement(mv, "Float64", attrs)
    for k, text in enumerate(indicators):
        ET.SubElement(mv, "Float64", name=f"z[{k}]", valueReference=str(400 + k),
                      causality="local", variability="continuous", initial="calculated",
                      description=f"event indicator: {text}")
    ms = ET.SubElement(root, "ModelStructure")
    for v in variables:
        if v.causality == "output":
            ET.SubElement(ms, "Output", valueReference=str(v.vr))
    for v in variables:
        if v.derivative_of is not None:
            ET.SubElement(ms, "ContinuousStateDerivative", valueReference=str(v.vr))
    for v in variables:
        if v.initial == "calculated":
            ET.SubElement(ms, "InitialUnknown", valueReference=str(v.vr))
    for k in range(len(indicators)):
        ET.SubElement(ms, "EventIndicator", valueReference=str(400 + k))
    return root
