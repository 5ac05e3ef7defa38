# Four agents at the corners of a tetrahedron around a leader on a helix, in space
# (dimension: 3, docs/dimensions.md, docs/formations.md).
#   ftc simulate scenarios/tetrahedron-3d.yaml --report
#   ftc run scenarios/tetrahedron-3d.yaml --scheme implicit --dt 1e-4 --period 1e-3
# The leader climbs a helix: x0(t) = (2 cos t, 2 sin t, 0.5 t) m, so v0(0) = (0, 2, 0.5) m/s
# and u0(t) = (-2 cos t, -2 sin t, 0) m/s^2, |u0| <= 2 on each axis. Follower i keeps the
# offset d_i from it, the corners (+-0.8, +-0.8, +-0.8) m with an even number of minus signs: a
# regular tetrahedron of edge 0.8 * 2 sqrt(2) = 2.26 m. Each axis is the paper's problem on its
# own (its own u0max and delta_i), so every bound of the paper holds per axis.
name: tetrahedron-3d
protocol: autonomous
dimension: 3

leader:
  x: [2.0, 0.0, 0.0]            # m
  v: [0.0, 2.0, 0.5]            # m/s
  input:                        # one signal per axis, m/s^2
    - {type: cosine, amplitude: 2.0, omega: 1.0, phase: 3.141592653589793}   # -2 cos t
    - {type: sine, amplitude: 2.0, omega: 1.0, phase: 3.141592653589793}     # -2 sin t
    - {type: constant, value: 0.0}                                           # a steady climb
  u_max: [2.0, 2.0, 0.0]        # |u0| per axis: the climb has no acceleration

graph:
  edges: [[1, 2], [2, 3], [3, 4], [4, 1]]   # a ring
  leader_links: {1: 1.0, 3: 1.0}

followers:                      # disturbances: 0.3 sin(8 t + phase) per axis, delta_i = 0.3
  - {x: [-3.0, 1.0, 2.0], v: [0.0, 0.0, 0.0], xhat: [0.0, 0.0, 0.0], vhat: [0.0, 0.0, 0.0], offset: [0.8, 0.8, 0.8],
     disturbance: [{type: sine, amplitude: 0.3, omega: 8.0, phase: 0.1}, {type: sine, amplitude: 0.3, omega: 8.0, phase: 1.1}, {type: sine, amplitude: 0.3, omega: 8.0, phase: 2.1}], delta: 0.3}
  - {x: [1.0, -2.0, -1.0], v: [1.0, 0.0, 0.0], xhat: [0.0, 0.0, 0.0], vhat: [0.0, 0.0, 0.0], offset: [0.8, -0.8, -0.8],
     disturbance: [{type: sine, amplitude: 0.3, omega: 8.0, phase: 0.2}, {type: sine, amplitude: 0.3, omega: 8.0, phase: 1.2}, {type: sine, amplitude: 0.3, omega: 8.0, phase: 2.2}], delta: 0.3}
  - {x: [4.0, 3.0, 0.0], v: [0.0, -1.0, 0.0], xhat: [0.0, 0.0, 0.0], vhat: [0.0, 0.0, 0.0], offset: [-0.8, 0.8, -0.8],
     disturbance: [{type: sine, amplitude: 0.3, omega: 8.0, phase: 0.3}, {type: sine, amplitude: 0.3, omega: 8.0, phase: 1.3}, {type: sine, amplitude: 0.3, omega: 8.0, phase: 2.3}], delta: 0.3}
  - {x: [0.0, 0.0, -3.0], v: [0.0, 0.0, 1.0], xhat: [0.0, 0.0, 0.0], vhat: [0.0, 0.0, 0.0], offset: [-0.8, -0.8, 0.8],
     disturbance: [{type: sine, amplitude: 0.3, omega: 8.0, phase: 0.4}, {type: sine, amplitude: 0.3, omega: 8.0, phase: 1.4}, {type: sine, amplitude: 0.3, omega: 8.0, phase: 2.4}], delta: 0.3}

simulation:
  dt: 1.0e-5                    # forward Euler, the paper's scheme
  duration: 4.0                 # s: the tracking bound is 2.41 s
  tolerance: 1.0e-3
  sample_period: 1.0e-2
