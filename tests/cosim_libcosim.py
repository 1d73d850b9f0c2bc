"""The truck's .ssp run in OSP libcosim (libcosimpy from PyPI), a master we did not write: it
loads the unpacked SSP (SystemStructure.ssd and the FMUs), steps every FMU at a fixed step
(Jacobi-style: all FMUs in parallel on the previous step's values) and prints the final fuel and
distance as JSON.

    python tests/cosim_libcosim.py out/hybrid_ssp_dir 0.01 1369
"""

import json
import sys

from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver


def run(ssp_dir, step, stop):
    log_output_level(CosimLogLevel.WARNING)
    execution = CosimExecution.from_ssp_file(str(ssp_dir), step_size=int(round(step * 1e9)))
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)

    def probe(instance, variable):
        index = execution.slave_index_from_instance_name(instance)
        refs = {v.name.decode(): v.reference for v in execution.slave_variables(index)}
        return index, refs[variable]

    fuel, distance = probe("engine", "fuel_used"), probe("vehicle", "distance")
    if not execution.simulate_until(int(round(stop * 1e9))):
        raise RuntimeError("libcosim stopped before the end")
    value = lambda p: observer.last_real_values(p[0], [p[1]])[0]
    return {"fuel_kg": value(fuel), "distance_m": value(distance)}


if __name__ == "__main__":
    print(json.dumps(run(sys.argv[1], float(sys.argv[2]), float(sys.argv[3]))))
