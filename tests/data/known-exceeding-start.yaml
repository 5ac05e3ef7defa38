# A start that `ftc verify` found on the paper's example (sample 0 of seed 1, non-autonomous):
# with the paper's T_alpha = 0.016 s its velocity estimate settles after Theorem 5's bound
# t0 + eta_1 T_c1 = 0.09704 s. tests/integration/test_verify.py replays it with the paper's
# design (exceeds) and with the corrected one (within its bound); docs/paper-notes.md,
# "Theorem 5, corrected".
name: known-exceeding-start
protocol: non-autonomous
leader:
  x: -3.6317929538835023
  v: 24.805290616066074
  input:
    type: cosine
    amplitude: 4
    omega: 2
    phase: 0
    offset: 0
  u_max: 4
followers:
  - x: -56.400336281873784
    v: 36.826758170156637
    xhat: -0.47754810625692901
    vhat: 0.13368175352345782
    disturbance:
      type: sine
      amplitude: -0.13757491889436235
      omega: 40
      phase: 0.10000000000000001
      offset: 0
      quadrature: -0.060824310531599105
    delta: 1
  - x: -1.8674961807193191
    v: -0.021545919393220418
    xhat: 0.064606373228124458
    vhat: 6183.099762922523
    disturbance:
      type: sine
      amplitude: 0.52861187720579816
      omega: 40
      phase: 0.20000000000000001
      offset: 0
      quadrature: -0.0025010760488648563
    delta: 1
  - x: 1100.7815525456917
    v: -13.617584438019268
    xhat: 8.4202925387555574
    vhat: 2.3076999808804448
    disturbance:
      type: sine
      amplitude: -0.13911813629757327
      omega: 40
      phase: 0.29999999999999999
      offset: 0
      quadrature: 0.046390730983453823
    delta: 1
  - x: -0.14582395915100654
    v: -7.060528934540498
    xhat: -1459.7796242378799
    vhat: 33.230872203652488
    disturbance:
      type: sine
      amplitude: -0.079649476282648984
      omega: 40
      phase: 0.40000000000000002
      offset: 0
      quadrature: 0.063146369678798595
    delta: 1
  - x: -0.037848949869554893
    v: -0.0012290039514544666
    xhat: -84.428714564443666
    vhat: -8063.7414757813576
    disturbance:
      type: sine
      amplitude: -0.54541715110182898
      omega: 40
      phase: 0.5
      offset: 0
      quadrature: 0.78931000684754982
    delta: 1
graph:
  edges:
    - [1, 3, 1]
    - [1, 4, 1]
    - [1, 5, 1]
    - [2, 5, 1]
  leader_links:
    1: 1
    2: 1
observer:
  alpha: 1
  beta: 2
  p: 1.5
  q: 3
  k: 0.5
  deadline_velocity: 0.10000000000000001
  deadline_position: 0.90000000000000002
  zeta_x: 0
controller:
  alpha1: 0.25
  beta1: 4
  alpha2: 0.25
  beta2: 4
  p: 1.5
  q: 3
  k: 0.5
  T1: 1
  T2: 1
  start: 0
non_autonomous:
  design: paper
  alpha_hat: [220, 90, 1.8]
  T: [0.016, 0.055, 1.5]
  t0: 0
simulation:
  dt: 1.0000000000000001e-05
  duration: 3
  tolerance: 0.001
  sample_period: 0.001
  scheme: euler
