# The issue-5 benchmark, detailed contact: the 2 km of speed_2km.yaml with the boundary-element
# normal problem and Kalker's exact theory at all eight wheels (1 mm elements, solver tolerances
# 1e-6 / 1e-5), generalized-α at 1 ms; the start equilibrium comes from the cheap stages (the
# detailed forces are too rough for its finite differences, docs/vehicle.md). One thread here;
# `embers run` with the same overrides and `--threads 2` uses both cores (docs/performance.md).
# Run:  embers study models/studies/speed_2km_detailed.yaml     (long: ≈ 45 min on one core before the FFT lengths of session 10, ≈ 24 min on two since)
name: speed_2km_detailed
output: speed_2km_detailed_out      # relative to this file
models:                             # relative to this file
  - ../coach/coach_60E1_1to40_1435.yaml
set: ["parameters.length=2000"]
variants:
  - name: bem_exact_galpha
    set: ["forces.contact_ws1.normal=bem", "forces.contact_ws1.tangential=exact", "forces.contact_ws1.bem={normal_tolerance: 1.0e-6, tangential_tolerance: 1.0e-5}", "forces.contact_ws2.normal=bem", "forces.contact_ws2.tangential=exact", "forces.contact_ws2.bem={normal_tolerance: 1.0e-6, tangential_tolerance: 1.0e-5}", "forces.contact_ws3.normal=bem", "forces.contact_ws3.tangential=exact", "forces.contact_ws3.bem={normal_tolerance: 1.0e-6, tangential_tolerance: 1.0e-5}", "forces.contact_ws4.normal=bem", "forces.contact_ws4.tangential=exact", "forces.contact_ws4.bem={normal_tolerance: 1.0e-6, tangential_tolerance: 1.0e-5}", "integrator.method=generalized_alpha", "integrator.h_fixed=1.0e-3", "integrator.rho_inf=0.5", "integrator.rtol=0.1", "integrator.atol=1.0e-4", "scenario.equilibrium_overrides=[\"forces.contact_ws1.normal=hertz\", \"forces.contact_ws1.tangential=fastsim\", \"forces.contact_ws1.bem=null\", \"forces.contact_ws2.normal=hertz\", \"forces.contact_ws2.tangential=fastsim\", \"forces.contact_ws2.bem=null\", \"forces.contact_ws3.normal=hertz\", \"forces.contact_ws3.tangential=fastsim\", \"forces.contact_ws3.bem=null\", \"forces.contact_ws4.normal=hertz\", \"forces.contact_ws4.tangential=fastsim\", \"forces.contact_ws4.bem=null\"]"]
map: {contact: contact_ws1, side: right, from: 350, to: 650}
lateral: ws1.q.ty
