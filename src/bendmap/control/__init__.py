"""Closed-loop control on measured angles: the hysteresis-aware map as feed-forward, the
tracker's angles as feedback.

- :mod:`.settings`: :class:`~bendmap.control.settings.ControlSettings` (tolerance, command
  budget, averaging window, dead band, tension limits);
- :mod:`.result`: the typed :class:`~bendmap.control.result.TargetResult` (reached or not,
  and why: :data:`~bendmap.control.result.REASONS`);
- :mod:`.target`: :class:`~bendmap.control.target.ClosedLoopController`, one target of one unit
  on any :class:`bendmap.robot.Robot` (the twin or a bench): command, settle, measure, correct;
- :mod:`.faults`: a lost frame, an implausible or a frozen reading stops, relaxes, reports;
- :mod:`.particles`: candidate twins of the trial's scatter, weighted by the readings, that
  predict where a tension path lands (the stick-slip lattice of both branches);
- :mod:`.vernier`: the next tension path (T_s alone, or a detour through another T_l that
  lands between the lattice's points), chosen on those predictions;
- :mod:`.method`: ``method closed-loop`` for the validation protocol
  (:class:`~bendmap.control.method.ClosedLoopMethod`);
- :mod:`.path`: a planned tension schedule executed step by step with the measured angles
  correcting each step (:func:`~bendmap.control.path.execute_plan_closed_loop`).

``docs/control.md`` explains the rules and gives the results on the twin.
"""
