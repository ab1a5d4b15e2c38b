# The issue-5 benchmark, cheap contact: 2 km at 200 km/h (36.2 s simulated) on S1002 / 60E1 1:40
# / 1435 with the ERRI B176 low irregularity, one thread; the report's table gives the wall time
# and the real-time factor of each variant (docs/performance.md, "Coach").
#   table_bdf      geometry tables + Hertz + FASTSIM 20 × 20, BDF rtol 1e-4 (the models' integrator:
#                  resolves the ≈ 400 Hz contact vibration)
#   table_galpha   the same contact, generalized-α at 1 ms with ρ∞ = 0.5 (steps over it,
#                  docs/integrators.md)
#   online_galpha  online contact search + region Hertz + FASTSIM (the models' contact), 1 ms
# Run:  embers study models/studies/speed_2km.yaml     (≈ 2.5 min on one core)
name: speed_2km
output: speed_2km_out               # relative to this file
models:                             # relative to this file
  - ../coach/coach_60E1_1to40_1435.yaml
set: ["parameters.length=2000"]
variants:
  - {name: table_bdf, set: ["forces.contact_ws1.geometry=table", "forces.contact_ws2.geometry=table", "forces.contact_ws3.geometry=table", "forces.contact_ws4.geometry=table"]}
  - {name: table_galpha, set: ["forces.contact_ws1.geometry=table", "forces.contact_ws2.geometry=table", "forces.contact_ws3.geometry=table", "forces.contact_ws4.geometry=table", "integrator.method=generalized_alpha", "integrator.h_fixed=1.0e-3", "integrator.rho_inf=0.5", "integrator.rtol=0.1", "integrator.atol=1.0e-4"]}
  - {name: online_galpha, set: ["integrator.method=generalized_alpha", "integrator.h_fixed=1.0e-3", "integrator.rho_inf=0.5", "integrator.rtol=0.1", "integrator.atol=1.0e-4"]}
map: {contact: contact_ws1, side: right, from: 350, to: 650}
lateral: ws1.q.ty
