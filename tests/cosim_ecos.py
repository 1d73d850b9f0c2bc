"""The truck's .ssp run in Ecos (ecospy from PyPI, which needs the Debian package libtbb12), a
master we did not write: it loads the packed .ssp, applies its one named parameter set at
initialization, steps it at a fixed step and prints the final fuel and distance as JSON.

    python tests/cosim_ecos.py out/hybrid.ssp 0.01 1369
"""

import json
import sys

from ecospy import EcosSimulation

#: The name every component's parameter set has in the .ssp hevesim packs.
PARAMETER_SET = "parameters"


def run(ssp, step, stop):
    sim = EcosSimulation(step_size=step, ssp_path=str(ssp))
    try:
        sim.init(parameter_set=PARAMETER_SET)
        sim.step_until(stop)
        return {"fuel_kg": sim.get_real("engine::fuel_used"), "distance_m": sim.get_real("vehicle::distance"),
                "time": sim.get_time()}
    finally:
        sim.terminate()


if __name__ == "__main__":
    print(json.dumps(run(sys.argv[1], float(sys.argv[2]), float(sys.argv[3]))))
