"""The Jexo exoskeleton cell (thesis 3.3, extended), ROS-free: everything the cell computes.

An upper-limb exoskeleton carries a laser (the blasting point) along a path on a wall under
admittance control; pcrc reads the operator's grip and decides when the exoskeleton's guidance
may act. One module per thing the cell holds:

* :mod:`~pcrc_nodes.core.jexo.params` -- the admittance and guidance constants and the
  simulated human's injected timings and sizes (``JexoParams``, the ``thesis`` preset);
* :mod:`~pcrc_nodes.core.jexo.events` -- the injected ground truth (``EventKind``,
  ``TrueEvent``);
* :mod:`~pcrc_nodes.core.jexo.guidance` -- the guidance law, eqs (3.2)-(3.4), and the two loops
  (``guidance_force``; ``ClosedPath``, the same values in plain floats);
* :mod:`~pcrc_nodes.core.jexo.pointing` -- the pointing model: the joints that aim the laser
  (``joint_positions``; the arm lengths ``config/urdf/jexo.urdf`` repeats);
* :mod:`~pcrc_nodes.core.jexo.plant` -- the plant and the simulated human: open loop
  (``simulate``, a whole session) and closed loop (``JexoSim``, stepped with the command the
  mux forwarded);
* :mod:`~pcrc_nodes.core.jexo.controller` -- pcrc's side of the guidance (``Guide``: F_R on
  the locked path);
* :mod:`~pcrc_nodes.core.jexo.assist` -- the cell's rules A1-A4 and the assist node's work per
  message (``AssistRules``, ``AssistPipeline``);
* :mod:`~pcrc_nodes.core.jexo.inputs` -- what the assist node accepts of its decoded inputs
  (``AssistInputs``, shared with the bag replays);
* :mod:`~pcrc_nodes.core.jexo.session` -- the whole cell closed in one process
  (``run_session``) and its scoring against the injected truth.

The modules import each other only downwards in that order (``grip`` supplies the sensor model
and the reaction detector). The package re-exports nothing: import from the module that holds a
name. Pure: no ROS imports (a test enforces it).
"""
