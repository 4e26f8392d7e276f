"""Systems as SSP 1.0 archives (System Structure and Parameterization, Modelica Association).

    export_ssp(system, fmu_dir, "driveline.ssp")   # SystemStructure.ssd + resources/*.fmu
    system = import_ssp("driveline.ssp", unpack_dir)  # back into our layer

The .ssd has one System whose Elements are the FMUs (each with its input,
output and parameter connectors, with units), the connections, the units
with their SI base exponents, the parameter values as inline ParameterBindings,
and a DefaultExperiment.  What SSP has no place for (communication step,
output interval, the variables to record, a swapped block's port map, the
topology's metric data, a type "fmu" block's declared bonds) goes into one
Annotation of type `org.backlash-fmu.system` in the System's Annotations, so
the round trip gives back the same System; beside it, OpenModelica's
annotation with a FixedStepMaster at the system's step, which OMSimulator
needs to take the system as a co-simulation one and to step it at that step
(docs/interoperability.md).  Connectors and parameter values are Real,
Integer, Boolean or String, as the FMUs declare them; a String parameter is
a ParameterBinding only (no connector: there is no signal to connect).
Other tools ignore those annotations; libcosim and fmpy.ssp read the rest.
"""
from __future__ import annotations

import contextlib
import json
import math
import shutil
import stat
import zipfile
from pathlib import Path

from lxml import etree

from components.catalog import SPECS
from components.errors import BadInput
from components.units import BASE_ORDER, UNITS

from systems.model import Block, System
from systems.model.modeldescription import read

NS = {
    "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
    "ssc": "http://ssp-standard.org/SSP1/SystemStructureCommon",
    "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
}
ANNOTATION = "org.backlash-fmu.system"
OMS_ANNOTATION = "org.openmodelica"
OMS = "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"


def _q(prefix, tag):
    return f"{{{(OMS if prefix == 'oms' else NS[prefix])}}}{tag}"


def export_ssp(system: System, fmu_dir, path) -> Path:
    system.validate(fmu_dir)
    path = Path(path)
    root = etree.Element(_q("ssd", "SystemStructureDescription"), nsmap={**NS, "oms": OMS}, version="1.0",
                         name=system.name,
                         generationTool="backlash-fmu")
    sysel = etree.SubElement(root, _q("ssd", "System"), name=system.name)
    elements = etree.SubElement(sysel, _q("ssd", "Elements"))
    units_used = set()
    files = {}
    maps = {}
    fed = {(c.dst, c.input) for c in system.fmu_connections()}
    baked = {}
    for name, b in system.blocks.items():
        src = Path(system.fmu_path(name, fmu_dir))
        arc = f"resources/{src.name}"
        variables = read(src).variables
        if b.params and _takes_start_values(src):
            arc = f"resources/{name}.fmu"  # its own copy, with the system's values as its start values
            baked[arc] = (src, {variables[var].name: (variables[var], value)
                                for var, value in b.fmu_parameters().items()})
        else:
            files[arc] = src
        comp = etree.SubElement(elements, _q("ssd", "Component"), name=name, type="application/x-fmu-sharedlibrary",
                                source=arc)
        conns = etree.SubElement(comp, _q("ssd", "Connectors"))
        for v in variables.values():
            if v.causality not in ("input", "output", "parameter") or v.kind not in ("Real", "Integer", "Boolean",
                                                                                      "String"):
                continue
            if v.causality == "input" and (name, v.name) not in fed and v.name not in b.params:
                # an unconnected input keeps its start value; exposing it would let fmpy.ssp (0.3.x)
                # wire it to the source of the previous connection it looked at
                continue
            if v.causality == "parameter" and v.kind == "String":
                # no signal to connect: its value is a ParameterBinding only (OMSimulator refuses a
                # String connector: "Failed to import connector ... with type String")
                continue
            c = etree.SubElement(conns, _q("ssd", "Connector"), name=v.name, kind=v.causality)
            typed = etree.SubElement(c, _q("ssc", v.kind))
            if v.type == "Real" and v.unit:
                typed.set("unit", v.unit)
                units_used.add(v.unit)
        if b.params:
            pb = etree.SubElement(etree.SubElement(comp, _q("ssd", "ParameterBindings")), _q("ssd", "ParameterBinding"))
            ps = etree.SubElement(etree.SubElement(pb, _q("ssd", "ParameterValues")), _q("ssv", "ParameterSet"),
                                  version="1.0", name=f"{name}_parameters")
            params = etree.SubElement(ps, _q("ssv", "Parameters"))
            for var, value in b.fmu_parameters().items():
                p = etree.SubElement(params, _q("ssv", "Parameter"), name=var)
                if variables[var].kind == "Integer":
                    etree.SubElement(p, _q("ssv", "Integer"), value=str(int(value)))
                elif variables[var].kind == "Boolean":
                    etree.SubElement(p, _q("ssv", "Boolean"), value="true" if value else "false")
                elif variables[var].type == "String":
                    etree.SubElement(p, _q("ssv", "String"), value=str(value))
                else:
                    attrs = {"value": repr(float(value))}
                    if variables[var].unit:
                        attrs["unit"] = variables[var].unit
                    etree.SubElement(p, _q("ssv", "Real"), **attrs)
        if b.open:
            maps[name] = {"type": b.type, "map": {}, "bonds": dict(b.bonds), "node": dict(b.node)}
        elif b.fmu is not None:
            maps[name] = {"type": b.type, "map": dict(b.map)}
    cons = etree.SubElement(sysel, _q("ssd", "Connections"))
    for c in system.fmu_connections():
        etree.SubElement(cons, _q("ssd", "Connection"), startElement=c.src, startConnector=c.output,
                         endElement=c.dst, endConnector=c.input)
    # the System's annotations (last among its children, as the schema orders them): OpenModelica's,
    # which makes OMSimulator take the system as a co-simulation (weakly coupled) one stepped at the
    # system's step, and ours (OMSimulator refuses annotations at the top level of the .ssd)
    anns = etree.SubElement(sysel, _q("ssd", "Annotations"))
    oms = etree.SubElement(etree.SubElement(etree.SubElement(anns, _q("ssc", "Annotation"), type=OMS_ANNOTATION),
                                            _q("oms", "Annotations")), _q("oms", "SimulationInformation"))
    etree.SubElement(oms, _q("oms", "FixedStepMaster"), description="oms-ma", stepSize=repr(float(system.step)))
    ann = etree.SubElement(anns, _q("ssc", "Annotation"), type=ANNOTATION)
    if units_used:
        units = etree.SubElement(root, _q("ssd", "Units"))
        for u in sorted(units_used):
            unit = etree.SubElement(units, _q("ssc", "Unit"), name=u)
            exps = UNITS.get(u, {})
            etree.SubElement(unit, _q("ssc", "BaseUnit"),
                             **{k: str(exps[k]) for k in BASE_ORDER if k in exps})
    exp = etree.SubElement(root, _q("ssd", "DefaultExperiment"), startTime="0.0", stopTime=repr(float(system.stop)))
    # OMSimulator reads its logging interval here (and warns of "deprecated content" if nothing is here):
    # 0, every step, its default; an interval puts its samples on a grid that drifts from the
    # interval's multiples (samples at 0.009985 s for 0.01 s with 1e-4 s at a 5e-6 s step)
    info = etree.SubElement(etree.SubElement(etree.SubElement(etree.SubElement(exp, _q("ssd", "Annotations")),
                                                               _q("ssc", "Annotation"), type=OMS_ANNOTATION),
                                             _q("oms", "Annotations")), _q("oms", "SimulationInformation"))
    info.set("loggingInterval", "0.0")
    meta = {"step": system.step, "output_interval": system.output_interval, "record": list(system.record),
            "kind": system.kind, "info": system.info,
            "types": {n: b.type for n, b in system.blocks.items()}, "swapped": maps}
    etree.SubElement(ann, "system").text = json.dumps(meta)
    xml = etree.tostring(root, xml_declaration=True, encoding="UTF-8", pretty_print=True)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", xml)
        for arc, src in files.items():
            z.write(src, arc)
        for arc, (src, values) in baked.items():
            z.writestr(arc, with_start_values(src, values))
    return path


def _takes_start_values(fmu) -> bool:
    """Our Python FMUs read resources/start_values.json at instantiation (components.fmi.slave)."""
    with zipfile.ZipFile(fmu) as z:
        return "resources/pyfmu_guid.txt" in z.namelist()


def _start_text(var, value) -> str:
    if var.kind == "Boolean":
        return "true" if value else "false"
    if var.kind == "Integer":
        return str(int(value))
    if var.type == "String":
        return str(value)
    return repr(float(value))


LONG_START = 1 << 16  # characters: a start value longer than this is not written into the modelDescription


def with_start_values(fmu, values: dict) -> bytes:
    """A copy of one of our FMUs whose parameters start at `values` ({name: (Variable, value)}):
    the modelDescription's start values and resources/start_values.json (which the FMU applies at
    instantiation) say the same, but for a start value longer than LONG_START characters (a
    measured table), which only the resource file carries (the XML keeps the default); its GUID,
    derived from the original's and the values, is new in both the modelDescription and
    resources/pyfmu_guid.txt (the binary checks the one against the other)."""
    import io
    import uuid

    from components.fmi.slave import START_VALUES

    with zipfile.ZipFile(fmu) as z:
        members = {i.filename: (i, z.read(i.filename)) for i in z.infolist()}
    md = etree.fromstring(members["modelDescription.xml"][1])
    # a long table (a measured trace) stays out of the XML: resources/start_values.json carries it
    starts = {n: _start_text(var, value) for n, (var, value) in values.items()
              if len(_start_text(var, value)) <= LONG_START}
    for sv in md.iter("ScalarVariable"):
        if sv.get("name") in starts:
            sv[0].set("start", starts[sv.get("name")])
    data = {n: (v if isinstance(v, (str, bool, int)) else float(v)) for n, (_, v) in values.items()}
    guid = "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, md.get("guid") + json.dumps(data, sort_keys=True))) + "}"
    md.set("guid", guid)
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as z:
        for n, (info, raw) in members.items():
            if n == "modelDescription.xml":
                raw = etree.tostring(md, xml_declaration=True, encoding="UTF-8")
            elif n == "resources/pyfmu_guid.txt":
                raw = (guid + "\n").encode()
            z.writestr(info, raw)
        z.writestr(f"resources/{START_VALUES}", json.dumps(data, indent=1) + "\n")
    return out.getvalue()


# An archive is unpacked only within these bounds: a few FMUs of a few MB each are what a system
# holds; a zip bomb (2.3 MB that writes 2 GiB) or an archive of a million entries is refused.
MAX_MEMBERS = 1000
MAX_BYTES = 1 << 30       # everything unpacked
MAX_SSD_BYTES = 64 << 20  # SystemStructure.ssd alone, read into memory


class SspError(BadInput):
    """An archive that is refused: named with the archive and the member or component."""


def _archive(path) -> zipfile.ZipFile:
    path = Path(path)
    if not path.is_file():  # a device (/dev/zero) or a FIFO would hang inside zipfile
        raise SspError(f"{str(path)!r} " + ("is not a regular file" if path.exists() else "does not exist"))
    try:
        z = zipfile.ZipFile(path)
    except zipfile.BadZipFile as e:
        raise SspError(f"{str(path)!r} is not an SSP archive (zip): {e}") from None
    infos = z.infolist()
    if len(infos) > MAX_MEMBERS:
        z.close()
        raise SspError(f"{path}: {len(infos)} members, more than the {MAX_MEMBERS} an archive may hold")
    for i in infos:
        mode = i.external_attr >> 16
        parts = Path(i.filename).parts
        why = ("an absolute path" if i.filename.startswith(("/", "\\")) or Path(i.filename).is_absolute()
               else "a path with '..'" if ".." in parts or "\\" in i.filename
               else "not a regular file" if stat.S_IFMT(mode) not in (0, stat.S_IFREG, stat.S_IFDIR) else None)
        if why:
            z.close()
            raise SspError(f"{path}: member {i.filename!r} is {why}")
    return z


def _ssd(z: zipfile.ZipFile, path) -> bytes:
    try:
        info = z.getinfo("SystemStructure.ssd")
    except KeyError:
        raise SspError(f"{path}: no SystemStructure.ssd") from None
    if info.file_size > MAX_SSD_BYTES:
        raise SspError(f"{path}: SystemStructure.ssd is {info.file_size} bytes, more than {MAX_SSD_BYTES}")
    with z.open(info) as f:
        data = f.read(MAX_SSD_BYTES + 1)
    if len(data) > MAX_SSD_BYTES:  # the header's size can lie
        raise SspError(f"{path}: SystemStructure.ssd is larger than {MAX_SSD_BYTES} bytes")
    return data


def _unpack(z: zipfile.ZipFile, path, unpack_dir: Path):
    """Every member below unpack_dir, counting the bytes actually written (not the headers')."""
    root = unpack_dir.resolve()
    written = []  # the files this call wrote, taken back if the archive is refused half-way
    try:
        _unpack_members(z, path, unpack_dir, root, written)
    except BaseException:
        for f in reversed(written):
            with contextlib.suppress(OSError):
                f.unlink()
        raise


def _unpack_members(z, path, unpack_dir, root, written):
    total = 0
    for info in z.infolist():
        target = (unpack_dir / info.filename).resolve()
        if target != root and root not in target.parents:
            raise SspError(f"{path}: member {info.filename!r} would be unpacked outside {str(unpack_dir)!r}")
        if info.is_dir():
            target.mkdir(parents=True, exist_ok=True)
            continue
        target.parent.mkdir(parents=True, exist_ok=True)
        if not target.exists():
            written.append(target)
        with z.open(info) as src, open(target, "wb") as dst:
            while chunk := src.read(1 << 20):
                total += len(chunk)
                if total > MAX_BYTES:
                    raise SspError(f"{path}: unpacks to more than {MAX_BYTES} bytes")
                dst.write(chunk)


def validate_ssp(path):
    """Validate SystemStructure.ssd against the SSP 1.0 schema (the XSDs that ship with fmpy)."""
    from fmpy.ssp.ssd import validate_tree

    with _archive(path) as z:
        try:
            root = etree.fromstring(_ssd(z, path))
        except etree.XMLSyntaxError as e:
            raise SspError(f"{path}: SystemStructure.ssd is not XML: {e}") from None
    try:
        validate_tree(root, "SystemStructureDescription.xsd")
    except Exception as e:  # noqa: BLE001 - fmpy raises a bare Exception with the schema's messages
        lines = [line for line in str(e).splitlines()[1:] if line.strip()] or [str(e)]
        raise SspError("\n".join(f"{path}: SystemStructure.ssd does not follow the SSP 1.0 schema: {line}"
                                  for line in lines)) from None


def _source(path, unpack_dir: Path, name, source) -> Path:
    """A component's FMU: a file of the archive, never a path outside it."""
    if not source:
        raise SspError(f"{path}: component {name!r} has no source")
    if "://" in source or source.startswith(("/", "\\")) or Path(source).is_absolute():
        raise SspError(f"{path}: component {name!r}: source {source!r} is outside the archive (absolute)")
    src = (unpack_dir / source).resolve()
    if unpack_dir.resolve() not in src.parents:
        raise SspError(f"{path}: component {name!r}: source {source!r} is outside the archive")
    if not src.is_file():
        raise SspError(f"{path}: component {name!r}: source {source!r} is not a file of the archive")
    return src


def import_ssp(path, unpack_dir) -> System:
    """An SSP archive as a System; its FMUs are unpacked into unpack_dir and used from there.
    Refused (SspError): a non-regular file, too many members or bytes, a member or a component
    source outside the archive, two components of one name."""
    path, unpack_dir = Path(path), Path(unpack_dir)
    validate_ssp(path)
    fresh = not unpack_dir.exists()
    unpack_dir.mkdir(parents=True, exist_ok=True)
    try:
        return _import(path, unpack_dir)
    except BaseException:
        # a refused archive leaves nothing behind: the folder made for it goes (one that was there
        # before keeps what it had; _unpack takes back the files it wrote)
        if fresh:
            shutil.rmtree(unpack_dir, ignore_errors=True)
        raise


def _import(path: Path, unpack_dir: Path) -> System:
    with _archive(path) as z:
        _unpack(z, path, unpack_dir)
    root = etree.parse(str(unpack_dir / "SystemStructure.ssd")).getroot()
    meta = _meta(path, root)
    sysel = root.find("ssd:System", NS)
    blocks = {}
    for comp in sysel.findall("ssd:Elements/ssd:Component", NS):
        name = comp.get("name")
        if name in blocks:
            raise SspError(f"{path}: two components named {name!r}")
        src = _source(path, unpack_dir, name, comp.get("source"))
        swapped = meta.get("swapped", {}).get(name)
        btype = meta.get("types", {}).get(name) or read(src).model_name
        inverse = {v: k for k, v in (swapped or {}).get("map", {}).items()}
        params = {}
        for p in comp.findall("ssd:ParameterBindings/ssd:ParameterBinding/ssd:ParameterValues/ssv:ParameterSet/"
                              "ssv:Parameters/ssv:Parameter", NS):
            params[inverse.get(p.get("name"), p.get("name"))] = _value(path, name, p)
        if btype == "fmu" or (btype not in SPECS and name not in meta.get("types", {})):
            # any other FMU (also one from another tool's archive): a block with its own ports
            blocks[name] = Block("fmu", params, fmu=str(src), bonds=(swapped or {}).get("bonds", {}),
                                 node=(swapped or {}).get("node", {}))
        elif btype not in SPECS:
            raise SspError(f"{path}: component {name!r} is a {btype!r}, not a block of this library "
                             f"(known: {', '.join(SPECS)}, or 'fmu')")
        elif swapped:
            blocks[name] = Block(btype, params, fmu=str(src), map=swapped["map"])
        else:
            # our own FMU, taken from the archive
            blocks[name] = Block(btype, params, fmu=str(src), map={})
    connections = []
    for c in sysel.findall("ssd:Connections/ssd:Connection", NS):
        s_name, d_name = c.get("startElement"), c.get("endElement")
        for end in (s_name, d_name):
            if end not in blocks:
                raise SspError(f"{path}: connection {s_name}.{c.get('startConnector')} -> {d_name}."
                               f"{c.get('endConnector')}: no component {end!r}; components: {', '.join(blocks)}")
        s_inv = {v: k for k, v in blocks[s_name].map.items()}
        d_inv = {v: k for k, v in blocks[d_name].map.items()}
        connections.append(f"{s_name}.{s_inv.get(c.get('startConnector'), c.get('startConnector'))} -> "
                           f"{d_name}.{d_inv.get(c.get('endConnector'), c.get('endConnector'))}")
    exp = root.find("ssd:DefaultExperiment", NS)
    stop = _number(path, "DefaultExperiment stopTime", exp.get("stopTime")) if exp is not None and \
        exp.get("stopTime") else 1.0
    return System(root.get("name"), blocks, connections, record=meta.get("record", []),
                  step=meta.get("step", 1e-5), stop=stop, output_interval=meta.get("output_interval"),
                  kind=meta.get("kind", ""), info=meta.get("info", {}))


def _number(path, what, text) -> float:
    try:
        x = float(text)
    except (TypeError, ValueError):
        x = math.nan
    if not math.isfinite(x):
        raise SspError(f"{path}: {what} = {text!r} is not a finite number")
    return x


def _value(path, component, p):
    """A ParameterBinding's value by its type element (Real, Integer, Boolean, String)."""
    what = f"component {component!r}: parameter {p.get('name')!r}"
    for tag, conv in (("Real", float), ("Integer", int)):
        el = p.find(f"ssv:{tag}", NS)
        if el is not None:
            try:
                return conv(el.get("value"))
            except (TypeError, ValueError):
                raise SspError(f"{path}: {what} = {el.get('value')!r} is not a {tag} value") from None
    el = p.find("ssv:Boolean", NS)
    if el is not None:
        if el.get("value") not in ("true", "false", "1", "0"):
            raise SspError(f"{path}: {what} = {el.get('value')!r} is not a Boolean value (true, false)")
        return el.get("value") in ("true", "1")
    el = p.find("ssv:String", NS)
    if el is None:
        raise SspError(f"{path}: {what} has no Real, Integer, Boolean or String value")
    return el.get("value")


# our annotation's keys -> (the type each must have, what it is)
META = {"step": ((int, float), "a number > 0 [s]"), "output_interval": ((int, float, type(None)), "a number > 0 [s]"),
        "record": (list, "a list of BLOCK.OUTPUT names"), "kind": (str, "a topology name"), "info": (dict, "a table"),
        "types": (dict, "a table of component types"), "swapped": (dict, "a table of swapped components")}


def _meta(path, root) -> dict:
    """Our own annotation (the step, the record list, block types): absent in another tool's
    archive, checked when present, since a hand-edited one is as likely as a foreign one."""
    # in the System since OMSimulator read our archives; at the top level before
    for a in root.findall("ssd:System/ssd:Annotations/ssc:Annotation", NS) + \
            root.findall("ssd:Annotations/ssc:Annotation", NS):
        if a.get("type") != ANNOTATION:
            continue
        el = a.find("system")
        try:
            meta = json.loads(el.text if el is not None and el.text else "")
        except ValueError as e:
            raise SspError(f"{path}: annotation {ANNOTATION!r}: its <system> is not valid JSON: {e}") from None
        if not isinstance(meta, dict):
            raise SspError(f"{path}: annotation {ANNOTATION!r}: its <system> must be a JSON object")
        for key, (types, what) in META.items():
            v = meta.get(key)
            if key in meta and (not isinstance(v, types) or isinstance(v, bool)):
                raise SspError(f"{path}: annotation {ANNOTATION!r}: {key} = {v!r} must be {what}")
        for key in ("step", "output_interval"):
            v = meta.get(key)
            if v is not None and not (math.isfinite(v) and v > 0):
                raise SspError(f"{path}: annotation {ANNOTATION!r}: {key} = {v!r} must be {META[key][1]}")
        return meta
    return {}


def fmpy_parameter_set(path):
    """The archive's ParameterBindings as the ParameterSet fmpy.ssp.simulate_ssp takes (it does not
    apply a component's bindings by itself)."""
    from fmpy.ssp.ssd import Parameter, ParameterSet, read_ssd

    ssd = read_ssd(str(path))
    pset = ParameterSet(name="bindings", parameters=[])
    for comp in ssd.system.elements:
        for binding in getattr(comp, "parameterBindings", []):
            for values in binding.parameterValues:
                for p in values.parameters:
                    pset.parameters.append(Parameter(name=f"{comp.name}.{p.name}", type=p.type, value=p.value))
    return pset
