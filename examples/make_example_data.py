"""Write the example measurement files in examples/data.

Every file is SYNTHESISED with fricdamp's simulator plus noise and quantisation (no rig was
measured); each says so in its header. Run ``python examples/make_example_data.py`` to make
them again (seeded, so the files come out the same, to the rounding of the simulator that
made them: solver changes since have moved some values by 1e-13 to 1e-9).
"""

from __future__ import annotations

import math
from pathlib import Path

import h5py
import numpy as np
import pyuff

import fricdamp as fd
from fricdamp.identify import write_csv
from fricdamp.studies.coelho2014 import Rig
from fricdamp.studies.coelho2014 import laws as laws_of_the_study

DATA = Path(__file__).parent / "data"
LABEL = "SYNTHESISED by examples/make_example_data.py with the fricdamp simulator; not measured"


def free_decay(generator):
    """VPDA free response from 0.35 rad with bearing friction, 12-bit encoder."""
    plant = fd.Oscillator.rotary(0.0342, 9.11, 0.12)
    result = fd.simulate(
        plant, fd.Coulomb(1.0), fd.laws.Passive(0.03), None, dt=1e-3, duration=3.0, x0=0.35
    )
    step = 2 * math.pi / 4096
    angle = np.round(result.displacement / step) * step
    write_csv(
        DATA / "free_decay.csv",
        {"time": result.time, "displacement": angle},
        {"time": "s", "displacement": "rad"},
        [
            LABEL,
            "VPDA joint J = 0.0342 kg m^2, K = 9.11 N m/rad, C = 0.12 N m s/rad,",
            "bearing friction 0.03 N m, 12-bit encoder; fit with mass = 0.0342",
        ],
    )


def friction_line(generator):
    """Slip torque of a rotary contact (mu_d = 3.3e-3 m) at several normal forces."""
    normal = np.repeat([30.0, 60.0, 90.0, 120.0], 4)
    torque = 3.3e-3 * normal + 0.03 + generator.normal(0.0, 0.003, normal.size)
    write_csv(
        DATA / "friction_line.csv",
        {"normal_force": normal + generator.normal(0.0, 0.3, normal.size), "friction": torque},
        {"normal_force": "N", "friction": "N m"},
        [LABEL, "mu_d = 3.3e-3 m, bearing friction 0.03 N m (the intercept)"],
    )


def jenkins_loop(generator):
    """Force-displacement loop of the Coelho placeholder damper at N = 20 N."""
    rig = Rig()
    w = 0.3 * rig.natural_frequency
    result = fd.simulate(
        rig.plant,
        rig.contact,
        fd.laws.Passive(20.0),
        fd.Harmonic(15.0, w),
        dt=2 * math.pi / w / 400,
        duration=6 * 2 * math.pi / w,
    )
    x, f = result.displacement[-800:], result.friction_force[-800:]
    write_csv(
        DATA / "jenkins_loop.csv",
        {
            "displacement": x + generator.normal(0.0, 2e-4 * np.ptp(x), x.size),
            "force": f + generator.normal(0.0, 0.04, f.size),
        },
        {"displacement": "m", "force": "N"},
        [LABEL, f"Jenkins kt = {rig.contact.tangential_stiffness:g} N/m, mu = 0.2, N = 20 N"],
    )


def receptances(generator):
    """Stepped-sine receptances of the placeholder rig at constant normal force (Fig. 8
    style) as UFF 58 and CSV, and the N = 0 one for the linear fit."""
    rig = Rig()
    wn = rig.natural_frequency
    omegas = wn * np.linspace(0.6, 2.2, 49)
    for normal in (0.0, 2.0, 10.0):
        sweep = fd.frequency_sweep(
            rig.plant,
            rig.contact,
            fd.laws.Passive(normal),
            omegas,
            force_amplitude=rig.force_amplitude,
            jobs=1,
            progress=False,
        )
        noisy = (
            sweep.receptance
            * (1 + generator.normal(0.0, 0.01, omegas.size))
            * np.exp(1j * generator.normal(0.0, 0.01, omegas.size))
        )
        name = f"receptance_N{normal:g}"
        write_csv(
            DATA / f"{name}.csv",
            {"omega": omegas, "receptance": noisy},
            {"omega": "rad/s", "receptance": "m/N"},
            [
                LABEL,
                "placeholder rig of spec 3.2 (m = 1 kg, k = 2.5e4 N/m, zeta = 1 %,",
                f"kt = 5e4 N/m, mu = 0.2), constant N = {normal:g} N, F0 = 1 N, 1 % noise",
            ],
        )
        if normal == 0.0:
            path = DATA / f"{name}.uff"
            path.unlink(missing_ok=True)
            record = pyuff.prepare_58(
                func_type=4,
                rsp_node=1,
                rsp_dir=1,
                ref_node=1,
                ref_dir=1,
                ord_data_type=6,
                data=noisy,
                x=omegas / (2 * math.pi),
                abscissa_spacing=1,
                abscissa_min=float(omegas[0] / (2 * math.pi)),
                abscissa_inc=float((omegas[1] - omegas[0]) / (2 * math.pi)),
                abscissa_spec_data_type=18,
                ordinate_spec_data_type=8,
                orddenom_spec_data_type=13,
                id1="SYNTHESISED receptance, N = 0",
                num_pts=omegas.size,
            )
            pyuff.UFF(str(path)).write_sets(record, mode="add")


def broadband(generator):
    """Random force and displacement of the rig with N = 0 (for H1), HDF5."""
    rig = Rig()
    step = 1e-3
    time = np.arange(0.0, 20.0, step)
    force = generator.normal(0.0, 1.0, time.size)
    result = fd.simulate(
        rig.plant,
        rig.contact,
        fd.laws.Passive(0.0),
        fd.ForceSeries(time, force),
        dt=step,
        duration=time[-1],
    )
    path = DATA / "broadband.h5"
    with h5py.File(path, "w") as handle:
        handle.attrs["note"] = LABEL
        displacement = result.displacement + generator.normal(0, 1e-7, time.size)
        for name, values, unit in (
            ("time", result.time, "s"),
            ("force", force, "N"),
            ("displacement", displacement, "m"),
        ):
            handle.create_dataset(name, data=values, compression="gzip").attrs["unit"] = unit


def ground_record(generator):
    """The synthetic accelerogram of examples/seismic.py (its own seed), in g, as a CSV."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("seismic", Path(__file__).parent / "seismic.py")
    seismic = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(seismic)
    record = seismic.ground_motion(seed=3, pga=3.0)
    write_csv(
        DATA / "ground_record.csv",
        {"time": record.time, "acceleration": record.acceleration / 9.80665},
        {"time": "s", "acceleration": "g"},
        [
            "SYNTHESISED by examples/make_example_data.py (examples/seismic.py's record); "
            "not a measured earthquake",
            "Kanai-Tajimi filtered white noise (2.5 Hz, damping 0.6), trapezoidal envelope,",
            "20 s at 100 samples/s, peak 3 m/s^2 (0.306 g)",
        ],
    )


def transmissibility_data(generator):
    """A shaker-table test of the frame of examples/transmissibility.py with the brace free
    (N = 0): X / Y over 0.5-2 omega_n with 1 % noise, CSV (its own seed, so adding it left
    the other files as they were)."""
    generator = np.random.default_rng(2010)
    mass, stiffness, zeta = 1000.0, 1.579e5, 0.02
    plant = fd.Oscillator.from_damping_ratio(mass, stiffness, zeta)
    omegas = np.linspace(0.5, 2.0, 60) * math.sqrt(stiffness / mass)
    sweep = fd.frequency_sweep(
        plant,
        fd.Jenkins(0.3, 2 * stiffness),
        fd.laws.Passive(0.0),
        omegas,
        base_amplitude=5e-3,
        jobs=1,
        progress=False,
    )
    noise = 1.0 + 0.01 * (
        generator.normal(size=omegas.size) + 1j * generator.normal(size=omegas.size)
    )
    write_csv(
        DATA / "transmissibility.csv",
        {"omega": omegas, "transmissibility": sweep.transmissibility * noise},
        {"omega": "rad/s", "transmissibility": "1"},
        [
            LABEL,
            f"frame m = {mass:g} kg, k = {stiffness:g} N/m, zeta = {zeta:g} (wn = "
            f"{math.sqrt(stiffness / mass):.4f} rad/s), brace free; base motion 5 mm, 1 % noise",
        ],
    )


def rig_record(generator):
    """A time record of the Coelho placeholder rig under case C (the study's gain, a
    boundary layer of 1e-2 m/s), driven by a 1 N chirp through resonance: force, the normal
    force a load cell reads and the displacement, 3 s at 1 kHz (its own seed). The normal
    force is clipped at 0 after its noise (a load cell about zero reads negative), the
    displacement quantised to 10 nm."""
    generator = np.random.default_rng(2015)
    rig = Rig()
    step, duration = 1e-3, 3.0
    time = np.arange(0.0, duration + step / 2, step)
    wn = rig.natural_frequency
    start, stop = 0.5 * wn, 2.0 * wn
    phase = start * time + 0.5 * (stop - start) / duration * time**2
    force = np.sin(phase)
    # the study's gain; a boundary layer of 1e-2 m/s: with the study's 1e-3 m/s a controller
    # sampled at 1 kHz (40 samples a period at omega_n) chatters, and the closed loop is
    # chaotic under this chirp (a 1e-9 change of mu grows to the response's size in 1.2 s)
    law = laws_of_the_study(rig, eta=1e-2)["case C"]
    result = fd.simulate(
        rig.plant, rig.contact, law, fd.ForceSeries(time, force), dt=step, duration=duration
    )
    normal = np.maximum(result.normal_force + generator.normal(0.0, 0.05, time.size), 0.0)
    displacement = result.displacement + generator.normal(0.0, 2e-7, time.size)
    write_csv(
        DATA / "rig_record.csv",
        {
            "time": time,
            "force": np.round(force, 5),
            "normal_force": np.round(normal, 3),
            "displacement": np.round(displacement / 1e-8) * 1e-8,
        },
        {"time": "s", "force": "N", "normal_force": "N", "displacement": "m"},
        [
            LABEL,
            f"Coelho placeholder rig m = {rig.mass:g} kg, k = {rig.stiffness:g} N/m, zeta = "
            f"{rig.damping_ratio:g}, Jenkins mu = {rig.friction_coefficient:g}, kt = "
            f"{rig.contact.tangential_stiffness:g} N/m; case C (gain 5e5 N/m, eta 1e-2 m/s, 1 kHz)",
            "chirp force 1 N, 0.5-2 omega_n over 3 s; load cell noise 0.05 N (clipped at 0),",
            "displacement noise 0.2 um, quantised to 10 nm",
        ],
    )


def rig_record_clamped(generator):
    """A second rig record: the same placeholder rig clamped at a constant 5 N (a dead
    weight: no load cell), driven by a 2 N chirp through resonance; force and displacement,
    3 s at 1 kHz (its own seed)."""
    generator = np.random.default_rng(2016)
    rig = Rig()
    step, duration = 1e-3, 3.0
    time = np.arange(0.0, duration + step / 2, step)
    wn = rig.natural_frequency
    start, stop = 0.5 * wn, 2.0 * wn
    force = np.round(2.0 * np.sin(start * time + 0.5 * (stop - start) / duration * time**2), 5)
    result = fd.simulate(
        rig.plant,
        rig.contact,
        fd.laws.Passive(5.0),
        fd.ForceSeries(time, force),
        dt=step,
        duration=duration,
    )
    displacement = result.displacement + generator.normal(0.0, 2e-7, time.size)
    write_csv(
        DATA / "rig_record_clamped.csv",
        {"time": time, "force": force, "displacement": np.round(displacement / 1e-8) * 1e-8},
        {"time": "s", "force": "N", "displacement": "m"},
        [
            LABEL,
            f"Coelho placeholder rig m = {rig.mass:g} kg, k = {rig.stiffness:g} N/m, zeta = "
            f"{rig.damping_ratio:g}, Jenkins mu = {rig.friction_coefficient:g}, kt = "
            f"{rig.contact.tangential_stiffness:g} N/m; a constant normal force of 5 N",
            "chirp force 2 N, 0.5-2 omega_n over 3 s; displacement noise 0.2 um, quantised "
            "to 10 nm",
        ],
    )


def main() -> None:
    DATA.mkdir(exist_ok=True)
    generator = np.random.default_rng(2014)
    for make in (
        free_decay,
        friction_line,
        jenkins_loop,
        receptances,
        broadband,
        ground_record,
        transmissibility_data,
        rig_record,
        rig_record_clamped,
    ):
        make(generator)
        print(f"wrote {make.__name__}")


if __name__ == "__main__":
    main()
