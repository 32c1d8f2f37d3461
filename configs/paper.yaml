# cadapt configuration (every key; see docs/configuration.md)

scenario:
  name: paper  # Scenario name; the default output folder is out/<name>/<date-time>/ (so one folder name: no '/', not . or .., no control characters, at most 128 characters).

simulation:
  duration: 60  # Simulated time. [s]
  sample_time: 0.001  # Control period T_s (the paper: 1 ms); at least 1e-6 s, and duration / sample_time at most 1e9 periods. [s]
  substeps: 10  # RK4 plant steps per control period (10 = 10 kHz physics); 1 to 10000.
  pe_window: 5  # Sliding window of the persistent-excitation report: smallest eigenvalue of the integral of W^T W over it (log column and metric pe_min_eig); the part of it within the run may keep at most 256 MiB (about 4000 s at 1 kHz for the twin, 100 s for the Panda). [s]

robot:
  model: two_link  # Robot model of the plant and the controller: two_link, the paper's twin (robot.l1 ... robot.I2); urdf, the serial arm of robot.urdf (docs/theory.md §10). (two_link | urdf)
  urdf: ""  # urdf: the arm's URDF file; a relative path is relative to the configuration file that names it (to the working directory for --set).
  base_link: ""  # urdf: fixed link the chain starts at; empty: the URDF's root.
  tip_link: ""  # urdf: link the chain ends at; empty: follow the moving joints from the base while there is exactly one (docs/theory.md §10.6).
  inertia_check: repair  # urdf: a link inertia outside the physical set (principal moments breaking the triangle inequality, or negative): repair replaces one within 10 % by the nearest physical inertia and warns (naming the link and the change); strict refuses it. Both refuse a larger one (docs/theory.md §10.6). (strict | repair)
  l1: 0.313  # Length of link 1 (the only geometry the controller knows). [m]
  l2: 0.3  # Length of link 2 (drawing only). [m]
  lc1: 0.12  # Joint 1 to the centre of mass of link 1. [m]
  lc2: 0.06  # Joint 2 to the centre of mass of link 2. [m]
  m1: 12  # Mass of link 1. [kg]
  m2: 3  # Mass of link 2. [kg]
  I1: 0.35  # Inertia of link 1 about its centre of mass. [kg m^2]
  I2: 0.025  # Inertia of link 2 about its centre of mass. [kg m^2]
  gravity: 9.81  # Gravitational acceleration. [m/s^2]
  torque_limits: [200, 30]  # Actuator limits per joint; the controller saturates to them and the plant clips to them. [N m]
  armature: [0, 0]  # Rotor inertia reflected to each joint, added to M_ii (urdf; two_link has none: zeros). [kg m^2]

plant:
  backend: analytic  # Physics of the simulated plant: our RK4 on the analytic model, or MuJoCo (docs/mujoco.md). (analytic | mujoco)
  mujoco_integrator: rk4  # mujoco: MuJoCo's integrator (opt.integrator, whatever the model file says): classical RK4, semi-implicit Euler, or implicit in velocity; the step is sample_time / substeps. (rk4 | euler | implicit)
  model_file: ""  # mujoco: MJCF file of the plant (n hinge or slide joints); empty: generated from the robot (two_link: models/two_link.xml; urdf: from its chain, docs/mujoco.md).
  initial_q: [0, 0]  # Initial joint positions q(0). [rad]
  initial_dq: [0, 0]  # Initial joint velocities dq(0). [rad/s]
  payload:
    mass: 0  # Payload change: a point mass added to the last link at plant.payload.at (two_link: the plant's m2 becomes m2 + mass; urdf: at the centre of mass of the tip body); the controller is not told. 0 = none. [kg]
    at: 30  # Time of the payload change. [s]
  friction:
    model: paper  # Friction truth model of the plant (docs/theory.md §7). (none | paper | stribeck | lugre | sigmoid)
    coulomb_pos: [7, 1.7]  # Coulomb level F_C+ for positive velocity. [N m]
    coulomb_neg: [6, 1.4]  # Coulomb level F_C- for negative velocity. [N m]
    viscous: [2.3, 0.18]  # Viscous coefficient F_v. [N m s/rad]
    tanh_slope: 100  # Slope k_p of tanh(k_p dq) in the truth model. [s/rad]
    static_level: [9, 2.2]  # stribeck, lugre: static (breakaway) level F_S. [N m]
    stribeck_velocity: [0.05, 0.05]  # stribeck, lugre: Stribeck velocity v_s. [rad/s]
    stribeck_exponent: 2  # stribeck: exponent delta of exp(-|dq/v_s|^delta) (lugre uses 2).
    lugre_sigma0: [10000, 2000]  # lugre: bristle stiffness sigma0 (viscous is sigma2). [N m/rad]
    lugre_sigma1: [150, 8]  # lugre: bristle damping sigma1. [N m s/rad]
    sigmoid_phi1: [13, 3.0999999999999996]  # sigmoid: height phi1 of phi1/(1 + exp(-phi2 (dq + phi3))) - phi1/(1 + exp(-phi2 phi3)) (docs/theory.md §7.8; the variation scales it). [N m]
    sigmoid_phi2: [10, 10]  # sigmoid: slope phi2 (> 0). [s/rad]
    sigmoid_phi3: [-0.015415067982725836, -0.01941560144409575]  # sigmoid: velocity offset phi3. [rad/s]
    variation:
      type: none  # Time variation of all friction coefficients. (none | drift | step)
      rate: 0  # drift: coefficients scale by 1 + rate t. [1/s]
      at: 30  # step: time of the step. [s]
      factor: 1  # step: scale of the coefficients after the step.

sensors:
  quantize: true  # Quantize joint positions to the encoder resolution.
  encoder_counts: [1024000, 655360]  # Encoder resolution per joint. [counts/rev]
  velocity: filtered  # filtered: backward difference + first-order low-pass; ideal: true velocity. (filtered | ideal)
  velocity_cutoff: 200  # Cut-off of the velocity low-pass. [Hz]

controller:
  type: composite_friction  # composite_friction: the paper's scheme; composite: without friction estimation; slotine_li: kappa = 0, no friction estimation; pd_gravity, computed_torque, composite_friction_lumped: baselines (docs/baselines.md). (composite_friction | composite | slotine_li | pd_gravity | computed_torque | composite_friction_lumped)
  update: implicit  # Discretization of the composite update law (docs/theory.md). (implicit | euler)
  regressor: slotine_li  # slotine_li: Y(q, dq, dq_r, ddq_r); paper: the literal Y(q, dq_r, ddq_r). (slotine_li | paper)
  friction_filter_argument: measured  # Velocity fed to the friction swapping filters W_C, W_v. (measured | reference)
  tanh_slope: 100  # Slope k of the controller's tanh(k x) regressor. [s/rad]
  composite_friction_terms: false  # composite_friction: add the composite terms -Gamma2 W_C^T kappa e, -Gamma3 W_v^T kappa e to the friction estimators (docs/theory.md §5.3).
  dead_zone: 0  # Width delta of a dead zone on s in the adaptation laws (docs/theory.md §5.3): the tracking terms use s_i - delta sat(s_i/delta), zero while abs(s_i) <= delta; the control law keeps s. 0 = off. [rad/s]
  adaptation: gradient  # Adaptation law of theta (composite, composite_friction; docs/theory.md §6.8): gradient, the paper's constant gain Gamma1; least_squares, the gain P of dP/dt = lambda(t) P - P W^T kappa W P with bounded-gain forgetting; memory, Gamma1 and a forgetting memory of the filtered regressor (composite learning). (gradient | least_squares | memory)
  least_squares:
    forgetting: 0.02  # least_squares: forgetting rate lambda_0 of lambda(t) = lambda_0 max(0, 1 - tr(Gamma1^-1 P) / (p k_0)); 0 = no forgetting; lambda_0 T_s at most 0.1. [1/s]
    gain_bound: 1000  # least_squares: k_0 > 0, the bound of tr(Gamma1^-1 P) / p at which forgetting stops (the mean gain in units of Gamma1; the largest is below p k_0); at most 1e12.
    initial_gain: 10  # least_squares: P(0) = initial_gain Gamma1 (> 0, at most 1e12).
    prediction_weight: 1000  # least_squares: c > 0 (at most 1e6), the law weighs the prediction error with c kappa instead of kappa: the tracking term's bias on the fit shrinks as 1/c.
  memory:
    forgetting: 0.05  # memory: forgetting rate sigma > 0 of the memory M = sigma int exp(-sigma (t - tau)) W^T kappa W dtau (its time constant 1/sigma); sigma T_s at most 0.1. [1/s]
    weight: 1000  # memory: weight w >= 0 (at most 1e6) of the memory's prediction error M theta + M_C theta_C + M_v theta_v - m_y beside W^T kappa e in the update of theta.
  model_error: 0  # computed_torque: relative error of its model (masses, inertias and friction scaled by 1 + model_error; 0 = the true model).
  gains:
    Lambda: [3, 3]  # Sliding-surface slope (n x n SPD; a list is a diagonal). [1/s]
    K_D: [100, 10]  # Damping on s (n x n SPD). [N m s/rad]
    lambda_f: 130  # Bandwidth of the swapping filter lambda_f/(s + lambda_f). [rad/s]
    Gamma1: [0.23, 0.86080155, 0.65305335, 0.3]  # Adaptation gain of theta (p x p SPD).
    kappa: [1, 1]  # Weight of the prediction error in the composite law (n x n SPD).
    Gamma2: [48, 18.48]  # Adaptation gain of the Coulomb estimates (n x n SPD).
    Gamma3: [36, 6.15]  # Adaptation gain of the viscous estimates (n x n SPD).
    Kp: [300, 30]  # pd_gravity: position gain K_p (n x n SPD). [N m/rad]
    Kv: [100, 10]  # pd_gravity: velocity gain K_v (n x n SPD). [N m s/rad]
    Lambda_ct: [20, 20]  # computed_torque: error dynamics poles, nu = ddq_d - 2 Lambda_ct de - Lambda_ct^2 e (n x n SPD). [1/s]
  projection:
    enabled: false  # Project every estimate onto its box after each update (docs/theory.md §5.3).
    theta_min: [0, 0, 0, 0]  # Lower bounds of theta (p); physical: theta > 0.
    theta_max: [1000, 1000, 1000, 1000]  # Upper bounds of theta (p).
    fc_min: [0, 0]  # Lower bounds of the Coulomb estimates (n). [N m]
    fc_max: [1000, 1000]  # Upper bounds of the Coulomb estimates (n). [N m]
    fv_min: [0, 0]  # Lower bounds of the viscous estimates (n). [N m s/rad]
    fv_max: [1000, 1000]  # Upper bounds of the viscous estimates (n). [N m s/rad]
  initial:
    theta_from: zero  # Initial estimate of theta where controller.initial.theta is []: zero, or nominal, the truth (the URDF's base parameters, the twin's theta*) each times 1 + nominal_error u, u uniform in [-1, 1] (docs/theory.md §10.9). (zero | nominal)
    nominal_error: 0.2  # nominal: largest relative error of each parameter (>= 0; 0 = the truth).
    nominal_seed: 1  # nominal: seed of the perturbation (the same seed, the same estimate on every platform).
    theta: [0, 0, 0, 0]  # Initial estimate of theta (p); [] = from controller.initial.theta_from.
    fc: [0, 0]  # Initial Coulomb estimates (n). [N m]
    fv: [0, 0]  # Initial viscous estimates (n). [N m s/rad]

trajectory:
  type: smooth_multisine  # Desired trajectory; smooth_multisine is the paper's (51); sine: the same smooth start with c_i sin(w t) alone (not persistently exciting); multisine: (51) with an amplitude and a phase per harmonic (c, c3, c5; phase1, phase3, phase5), as cadapt excite writes it. (smooth_multisine | sine | multisine)
  b: [1.0471975511965976, 1.0471975511965976]  # Offset b_i reached after the smooth start. [rad]
  c: [0.2617993877991494, 0.19634954084936207]  # Amplitude c_i of sin(w t) + cos(3 w t) + sin(5 w t). [rad]
  d: [0.3, 0.4]  # Smooth-start rate d_i of 1 - exp(-d t^3). [1/s^3]
  omega: [1.5, 1]  # Base frequency w_i. [rad/s]
  c3: [0.2617993877991494, 0.19634954084936207]  # multisine: amplitude of sin(3 w t + phase3) (the robot's c by default). [rad]
  c5: [0.2617993877991494, 0.19634954084936207]  # multisine: amplitude of sin(5 w t + phase5) (the robot's c by default). [rad]
  phase1: [0, 0]  # multisine: phase of c sin(w t + phase1). [rad]
  phase3: [1.5707963267948966, 1.5707963267948966]  # multisine: phase of the 3 w harmonic (pi/2: the cos 3 w t of (51)). [rad]
  phase5: [0, 0]  # multisine: phase of the 5 w harmonic. [rad]

log:
  decimation: 1  # Keep every N-th control period in log.csv (metrics use every period).

safety:
  enabled: true  # Run the safety supervisor between controller and actuators (docs/safety.md).
  position_min: [-3.14159, -3.14159]  # Lower joint position limits. [rad]
  position_max: [3.14159, 3.14159]  # Upper joint position limits. [rad]
  velocity_max: [10, 10]  # Joint speed limits |dq|. [rad/s]
  max_position_step: [0.05, 0.05]  # Largest plausible encoder change in one period. [rad]
  max_tracking_error: [0.5, 0.5]  # Largest tolerated |q - q_d|. [rad]
  theta_min: [-1000, -1000, -1000, -1000]  # Lower bounds of theta-hat (p) before the supervisor trips.
  theta_max: [1000, 1000, 1000, 1000]  # Upper bounds of theta-hat (p).
  fc_min: [-1000, -1000]  # Lower bounds of the Coulomb estimates. [N m]
  fc_max: [1000, 1000]  # Upper bounds of the Coulomb estimates. [N m]
  fv_min: [-1000, -1000]  # Lower bounds of the viscous estimates. [N m s/rad]
  fv_max: [1000, 1000]  # Upper bounds of the viscous estimates. [N m s/rad]
  max_saturation_time: 0.5  # Longest time a joint may sit at its torque limit; <= 0 disables. [s]
  action: damping  # Safe action after a fault: tau = -damping dq on joints with a plausible reading (0 on the others), or tau = 0. (damping | zero_torque)
  damping: [20, 2]  # Damping gains of the damping action. [N m s/rad]
  hold_time: 0.5  # Simulation: how long the safe action runs after a fault before the run ends. [s]

faults: []  # Injected faults, e.g. [{type: nan, joint: 1, at: 2.0}] (docs/safety.md).

realtime:
  period: 0.001  # Period of the real-time loop of cadapt run (must equal simulation.sample_time). [s]
  priority: 0  # SCHED_FIFO priority of the loop thread (1..99); 0 keeps the default scheduler.
  lock_memory: false  # mlockall the process before the loop (needs CAP_IPC_LOCK or a memlock limit).
  cpu: -1  # CPU to pin the loop thread to; -1 does not pin.
  log_ring: 16384  # Capacity of the ring carrying log rows from the loop to the writer thread (at most 256 MiB of rows: about 10^6). [rows]

hardware:
  udp:
    host: 127.0.0.1  # IPv4 address of the robot or simulator (udp hardware): a unicast address in dotted decimal; names such as localhost are not resolved.
    port: 47000  # Its UDP port (cadapt run --port overrides).
    timeout: 0.0005  # Longest wait for the state reply at the start of a period, at most realtime.period; a missed reply is a fault. [s]
    max_missed: 0  # Consecutive missed replies tolerated (the measurement is held); one more trips the supervisor.
  comedi:
    device: /dev/comedi0  # Comedi device file of the DAQ card.
    ao_subdevice: 1  # Analog-output sub-device (torque commands), 0..255.
    ao_range: 0  # Analog-output range index (comedi_get_range), 0..255.
    counter_subdevice: 5  # Encoder-counter sub-device (joint positions), 0..255, not the analog-output one.
    ao_channels: [0, 1]  # Analog-output channel of each joint.
    counter_channels: [0, 1]  # Counter channel of each joint.
    volts_per_nm: [0.05, 0.3]  # Amplifier scaling: output volts per commanded N m (sign included), non-zero. [V/(N m)]
    counts_per_rev: [1024000, 655360]  # Encoder counts per joint revolution as the counter counts them (after quadrature decoding). [counts/rev]
    encoder_sign: [1, 1]  # +1 or -1 per joint: direction of the counter relative to q.
    counter_bits: 24  # Width of the hardware counters (wrap-around is unwrapped). [bits]
