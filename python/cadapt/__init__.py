"""cadapt: composite adaptive control of robot manipulators with online friction estimation.

The C++ library from Python, with NumPy arrays in and out (float64; lists work too):

* models: ``TwoLinkArm(**params)``, ``UrdfArm(path, base_link=None, tip_link=None)``, with
  ``mass_matrix``, ``coriolis_matrix``, ``gravity``, ``regressor``, ``momentum_regressor``,
  ``remainder_regressor``, ``parameters()``;
* the paper's controller and the baselines (``CompositeAdaptiveController``, ...,
  ``make_controller(config)``), the friction truth models (``PaperFriction``,
  ``StribeckFriction``, ``LuGreFriction``, ``SigmoidFriction``, ``make_friction(name)``),
  trajectories (subclass ``Trajectory`` in Python), sensors, the plants (``SimulatedPlant``,
  ``MujocoPlant``, ``make_plant(config)``), every object of a run (``build_scenario(config)``);
* whole runs: ``simulate(config, overrides)`` (the supervisor's trip in ``.safety``; faults
  and ``safety.*`` through the configuration), ``compare(...)``, ``default_config()``,
  ``config_keys()``;
* offline identification: ``identify(log, config)`` (a log.csv or a ``simulate()`` result: base
  parameters and friction by least squares with uncertainties, a fragment to start a run from)
  and ``excite(config)`` (a better-conditioned exciting trajectory).

A configuration is a path to a YAML file, a dict (nested like the file, or dotted keys), or None
(the built-in paper experiment); overrides a dict ``{"controller.update": "euler"}``. Bad input
raises ValueError (``cadapt.ConfigError`` for a configuration, with the command line's message
and ``.key``). docs/python.md has the whole story.
"""

from ._cadapt import (  # noqa: F401  (the public names of the C++ module)
    __version__,
    ConfigError,
    RobotModel,
    TwoLinkArm,
    UrdfArm,
    FrictionModel,
    NoFriction,
    PaperFriction,
    StribeckFriction,
    LuGreFriction,
    SigmoidFriction,
    Trajectory,
    SmoothMultisineTrajectory,
    JointSensors,
    Controller,
    CompositeGains,
    CompositeOptions,
    CompositeAdaptiveController,
    PdGravityController,
    ComputedTorqueController,
    LumpedCompositeController,
    paper_gains,
    Plant,
    SimulatedPlant,
    MujocoPlant,
    mujoco_available,
    Scenario,
    feasible_available,
    excite_available,
)
from ._runs import (  # noqa: F401
    SimulationResult,
    ComparisonResult,
    simulate,
    compare,
    default_config,
    load_config,
    config_keys,
    build_scenario,
    make_controller,
    make_friction,
    make_plant,
)
from ._table import Table  # noqa: F401
from ._ident import IdentificationResult, identify  # noqa: F401
from ._excite import ExcitationResult, excite  # noqa: F401
from ._sweep import sweep  # noqa: F401
ConfigError.__module__ = "cadapt"  # as users spell it: cadapt.ConfigError
