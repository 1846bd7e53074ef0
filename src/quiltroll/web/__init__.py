"""``quiltroll serve``: a local web app (NiceGUI) to edit scenarios, run and study them with live
progress and cancel, and look at the results (docs/web.md).

Modules, one job each: :mod:`fields` (the editor's fields from the scenario metadata),
:mod:`safety` (what the browser may send), :mod:`jobs` (the process pool, progress, cancel),
:mod:`runs` (the run folders), :mod:`figures` (interactive plots), :mod:`routes` (zip, animation,
upload limit), :mod:`editor`, :mod:`cards`, :mod:`results` and :mod:`app` (the page). Only
``editor``, ``cards``, ``results`` and ``app`` import NiceGUI.
"""
