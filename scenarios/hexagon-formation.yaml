# Six agents in a hexagon around a leader on a circle, in the plane (dimension: 2,
# docs/dimensions.md, docs/formations.md).
#   ftc simulate scenarios/hexagon-formation.yaml --report
# The leader circles the origin: x0(t) = 3 (cos t, sin t) m, so v0(0) = (0, 3) m/s and
# u0(t) = -3 (cos t, sin t) m/s^2, |u0| <= 3 on each axis. Follower i (i = 1..6) keeps the
# offset d_i = 1.5 (cos((i-1) pi/3), sin((i-1) pi/3)) m from it, a regular hexagon of radius
# 1.5 m. Each axis is the paper's problem on its own (its own u0max and delta_i), so every
# bound of the paper holds per axis.
name: hexagon-formation
protocol: autonomous
dimension: 2

leader:
  x: [3.0, 0.0]                 # m
  v: [0.0, 3.0]                 # m/s
  input:                        # one signal per axis, m/s^2
    - {type: cosine, amplitude: 3.0, omega: 1.0, phase: 3.141592653589793}   # -3 cos t
    - {type: sine, amplitude: 3.0, omega: 1.0, phase: 3.141592653589793}     # -3 sin t
  u_max: 3.0                    # |u0| <= 3 on each axis (one value serves every axis)

graph:
  edges: [[1, 2], [2, 3], [3, 4], [4, 5], [5, 6], [6, 1]]   # a ring
  leader_links: {1: 1.0, 4: 1.0}

followers:                      # disturbances: 0.5 sin(10 t + phase) per axis, delta_i = 0.5
  - {x: [-4.0, 2.0], v: [0.0, 0.0], xhat: [0.0, 0.0], vhat: [0.0, 0.0], offset: [1.5, 0.0],
     disturbance: [{type: sine, amplitude: 0.5, omega: 10.0, phase: 0.1}, {type: sine, amplitude: 0.5, omega: 10.0, phase: 1.1}], delta: 0.5}
  - {x: [1.0, -3.0], v: [1.0, 0.0], xhat: [0.0, 0.0], vhat: [0.0, 0.0], offset: [0.75, 1.299038105676658],
     disturbance: [{type: sine, amplitude: 0.5, omega: 10.0, phase: 0.2}, {type: sine, amplitude: 0.5, omega: 10.0, phase: 1.2}], delta: 0.5}
  - {x: [5.0, 5.0], v: [0.0, -1.0], xhat: [0.0, 0.0], vhat: [0.0, 0.0], offset: [-0.75, 1.299038105676658],
     disturbance: [{type: sine, amplitude: 0.5, omega: 10.0, phase: 0.3}, {type: sine, amplitude: 0.5, omega: 10.0, phase: 1.3}], delta: 0.5}
  - {x: [-2.0, -5.0], v: [0.0, 0.0], xhat: [0.0, 0.0], vhat: [0.0, 0.0], offset: [-1.5, 0.0],
     disturbance: [{type: sine, amplitude: 0.5, omega: 10.0, phase: 0.4}, {type: sine, amplitude: 0.5, omega: 10.0, phase: 1.4}], delta: 0.5}
  - {x: [0.0, 0.0], v: [-1.0, 1.0], xhat: [0.0, 0.0], vhat: [0.0, 0.0], offset: [-0.75, -1.299038105676658],
     disturbance: [{type: sine, amplitude: 0.5, omega: 10.0, phase: 0.5}, {type: sine, amplitude: 0.5, omega: 10.0, phase: 1.5}], delta: 0.5}
  - {x: [6.0, -1.0], v: [0.0, 0.0], xhat: [0.0, 0.0], vhat: [0.0, 0.0], offset: [0.75, -1.299038105676658],
     disturbance: [{type: sine, amplitude: 0.5, omega: 10.0, phase: 0.6}, {type: sine, amplitude: 0.5, omega: 10.0, phase: 1.6}], delta: 0.5}

simulation:
  dt: 1.0e-5                    # forward Euler, the paper's scheme
  duration: 4.0                 # s: the tracking bound is 2.41 s
  tolerance: 1.0e-3
  sample_period: 1.0e-2
