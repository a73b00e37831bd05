controller: nominal
solver: rti
nmpc: {control_period_s: 0.05}
ocp: {base_step_m: 0.3, grid: [1, 2, 4, 8], weights: {slack: 50}}
rti: {iterations: 2, feedback_qps: 2}
sim: {mismatch_schedule: [{from_s: 60, mismatch: {tyre_front_peak_scale: 0.85}}]}
latency: {mode: measured, cpu_scale: 2}
