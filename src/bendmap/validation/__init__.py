"""The validation protocol of the paper's Section 3.1 (:mod:`.protocol`; its settings,
:mod:`.settings`; its rows, result and summaries, :mod:`.result`), its result files and
tables (:mod:`.io`) and the standard runs used by the CLI, the demo and the report
(:mod:`.runs`); multi-section robots: the section-bend validation (:mod:`.sections`; its
target grid, :mod:`.section_targets`; its calibrated maps, :mod:`.section_calibration`), its
files (:mod:`.section_io`), where its S-section error ratio goes (:mod:`.section_breakdown`)
and its open-loop floor, the best command per target scored on its own trials (a diagnostic,
:mod:`.section_floor`).
"""
