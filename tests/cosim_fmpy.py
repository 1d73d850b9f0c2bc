"""A co-simulation of an SSP system driven by fmpy alone, independent of the hevesim master:
it reads the .ssp, instantiates every FMU with fmpy's FMU2Slave, applies the parameter values,
propagates initial outputs and steps Gauss-Seidel in the order given.

    python tests/cosim_fmpy.py out/hybrid.ssp 0.02 controller engine motor driveline vehicle battery
"""

import sys
import tempfile
import xml.etree.ElementTree as ET
import zipfile
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave


def local(tag):
    return tag.rsplit("}", 1)[-1]


def read_ssd(path):
    root = ET.parse(path).getroot()
    components, connections = {}, []
    for el in root.iter():
        if local(el.tag) == "Component":
            params = []
            for p in el.iter():
                if local(p.tag) == "Parameter":
                    value = next(iter(p))
                    params.append((p.get("name"), local(value.tag), value.get("value")))
            components[el.get("name")] = (el.get("source"), params)
        elif local(el.tag) == "Connection":
            connections.append((el.get("startElement"), el.get("startConnector"), el.get("endElement"), el.get("endConnector")))
    return components, connections


class Unit:
    """One FMU instance with its variables by name."""

    def __init__(self, name, fmu_path):
        self.md = read_model_description(str(fmu_path))
        self.dir = extract(str(fmu_path))
        self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir, modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.vars = {v.name: v for v in self.md.modelVariables}
        self.slave.instantiate()

    def kind(self, name):
        t = self.vars[name].type
        return "Integer" if t == "Enumeration" else t

    def enum_value(self, name, item):
        declared = self.vars[name].declaredType
        return int(next(i.value for i in declared.items if i.name == item))

    def get(self, name):
        vr, k = [self.vars[name].valueReference], self.kind(name)
        return {"Real": self.slave.getReal, "Integer": self.slave.getInteger, "Boolean": self.slave.getBoolean}[k](vr)[0]

    def set(self, name, value):
        vr, k = [self.vars[name].valueReference], self.kind(name)
        {"Real": self.slave.setReal, "Integer": self.slave.setInteger, "Boolean": self.slave.setBoolean, "String": self.slave.setString}[k](vr, [value])


def run(ssp, step, order, stop=None, probes=()):
    """Runs the system; returns {probe: final value} and the end time."""
    work = Path(tempfile.mkdtemp(prefix="cosim-fmpy-"))
    with zipfile.ZipFile(ssp) as z:
        z.extractall(work)
    components, connections = read_ssd(work / "SystemStructure.ssd")
    units = {name: Unit(name, work / src) for name, (src, _) in components.items()}
    for name, (_, params) in components.items():
        u = units[name]
        u.slave.setupExperiment(startTime=0.0)
        for pname, tag, text in params:
            value = {"Real": float, "Integer": int, "Boolean": lambda s: s == "true", "String": lambda s: s.encode()}.get(tag)
            u.set(pname, u.enum_value(pname, text) if tag == "Enumeration" else value(text) if tag != "String" else text)
        u.slave.enterInitializationMode()
    into = {}
    for a, out, b, inp in connections:
        into.setdefault(b, []).append((inp, a, out))

    def feed(name):
        for inp, a, out in into.get(name, []):
            units[name].set(inp, units[a].get(out))

    for _ in range(2):
        for name in order:
            feed(name)
    for name in order:
        units[name].slave.exitInitializationMode()
    if stop is None:
        stop = units["controller"].get("cycle_duration")
    steps = int(round(stop / step))
    t = 0.0
    for k in range(steps):
        for name in order:
            feed(name)
            units[name].slave.doStep(t, step)
        t = (k + 1) * step
    result = {p: units[p.split(".")[0]].get(p.split(".")[1]) for p in probes}
    for u in units.values():
        u.slave.terminate()
        u.slave.freeInstance()
    return result, t


if __name__ == "__main__":
    ssp, step, order = sys.argv[1], float(sys.argv[2]), sys.argv[3:]
    values, t = run(ssp, step, order, probes=["engine.fuel_used", "vehicle.distance"])
    print(t, values)
