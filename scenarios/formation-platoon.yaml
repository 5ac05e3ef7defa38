# A platoon on a line: the paper's example (scenarios/paper-example.yaml) with formation
# offsets d_i = -i m, so follower i drives to x0(t) - i while every observer still estimates the
# leader's own state. The offsets change neither the gains nor the bounds: in y_i = x_i - d_i
# it is the paper's problem (docs/formations.md).
#   ftc simulate scenarios/formation-platoon.yaml
# The example of Section 6 of Trujillo et al. (Nonlinear Dynamics 2020), with the errata of
# docs/paper-notes.md applied. Units: s, m, m/s, m/s^2. See docs/scenario.md for every key.
name: formation-platoon
protocol: autonomous            # autonomous | non-autonomous

leader:
  x: -1.0                       # x0(0), m
  v: 0.0                        # v0(0), m/s
  input: {type: cosine, amplitude: 4.0, omega: 2.0}   # u0(t) = 4 cos(2t), m/s^2
  u_max: 4.0                    # |u0| <= u0max

# Fig. 2 is missing from the source; this graph has lambda_min(Q + B) = 0.29072 (docs/paper-notes.md item 7).
graph:
  edges: [[1, 3], [1, 4], [1, 5], [2, 5]]   # undirected, unit weights ([i, j, w] for others)
  leader_links: {1: 1.0, 2: 1.0}           # b_i > 0: follower i hears the leader

followers:                      # Delta_i(t) = sin(40 t + 0.1 i), delta_i = 1
                                # offset d_i: follower i tracks x0 + d_i, a platoon 1 m apart behind the leader
  - {x: -10.0, v: 0.0, xhat: -5.81, vhat: 5.57, disturbance: {type: sine, amplitude: 1.0, omega: 40.0, phase: 0.1}, delta: 1.0, offset: -1.0}
  - {x: -5.0,  v: 0.0, xhat: -7.82, vhat: -6.42, disturbance: {type: sine, amplitude: 1.0, omega: 40.0, phase: 0.2}, delta: 1.0, offset: -2.0}
  - {x: 0.0,   v: 0.0, xhat: 4.57,  vhat: 4.91, disturbance: {type: sine, amplitude: 1.0, omega: 40.0, phase: 0.3}, delta: 1.0, offset: -3.0}
  - {x: 5.0,   v: 0.0, xhat: 9.22,  vhat: 8.39, disturbance: {type: sine, amplitude: 1.0, omega: 40.0, phase: 0.4}, delta: 1.0, offset: -4.0}
  - {x: 10.0,  v: 0.0, xhat: 5.94,  vhat: -7.87, disturbance: {type: sine, amplitude: 1.0, omega: 40.0, phase: 0.5}, delta: 1.0, offset: -5.0}

observer:                       # Theorem 3
  alpha: 1.0
  beta: 2.0
  p: 1.5
  q: 3.0
  k: 0.5
  deadline_velocity: 0.1        # T_c1 (velocity), s  -- docs/paper-notes.md item 2
  deadline_position: 0.9        # T_c2 (position), s
  zeta_x: 0.0                   # docs/paper-notes.md item 4
  # kappa_x, kappa_v, zeta_v: computed from the theorem unless given here

controller:                     # Theorem 4
  alpha1: 0.25
  beta1: 4.0
  alpha2: 0.25
  beta2: 4.0
  p: 1.5
  q: 3.0
  k: 0.5
  T1: 1.0                       # That_c1, s
  T2: 1.0                       # That_c2, s
  start: 0.0                    # T'_o: active from t = 0 on the observer's estimates
  # zeta: u0max + delta_i unless given

non_autonomous:                 # Theorem 5, exponential Phi
  # The paper's T_alpha, T_beta: their windows cover less tau-time than the deadlines, so the
  # observer bounds of Theorem 5 are not guaranteed (`ftc design`; docs/paper-notes.md,
  # "Theorem 5, corrected"). `design: corrected` (the default) picks ones that do.
  design: paper
  alpha_hat: [220.0, 90.0, 1.8]
  T: [0.016, 0.055, 1.5]        # T_alpha, T_beta, T_gamma
  t0: 0.0
  # Tc3: That_c1 + That_c2 unless given

simulation:
  dt: 1.0e-5                    # forward Euler diverges at 1e-4 with these gains (notes)
  duration: 3.0                 # s
  tolerance: 1.0e-3             # settling-time tolerance on each error (Euler chatter at dt=1e-5 is ~1e-4)
  sample_period: 1.0e-3         # trajectory.csv row spacing, s
  scheme: euler                 # euler | implicit
