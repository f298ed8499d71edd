"""The experimental statics map: least squares (:mod:`.lsq`), curve fits per T_l level
(:mod:`.fitting`; their settings, :mod:`.fit_settings`; the fitted curve, :mod:`.curve`),
interpolation over T_l (:mod:`.levels`), the vectorised level kernel (:mod:`.kernel`), the
statics of one unit (:mod:`.unitmap`), :class:`~.map.StaticsMap` and
:func:`~.map.map_from_sweeps` (:mod:`.map`), the seven control modes (:mod:`.modes`), the
``StaticsLike`` protocol (:mod:`.protocol`) and the map files (:mod:`.io` the statics map,
:mod:`.io_hysteresis` the hysteresis map, :mod:`.io_sections` the multi-section map).
"""
