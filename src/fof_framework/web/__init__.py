"""The web editor (``fof serve``): the thesis' HFI (8.1.2) in a browser.

:mod:`.app` is the FastAPI application over a :class:`~fof_framework.editor.TaskEditor`
(:mod:`.session`), with demonstrations and their live recognition (:mod:`.demos`),
simulated runs (:mod:`.runs`), the 3D scene (:mod:`.scene`) and server-sent events
(:mod:`.events`); ``static/`` is the page (plain ES modules, no build step).
"""
