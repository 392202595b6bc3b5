"""Rendering and batch solving on a Dask cluster.

* ``cluster``: the ``--dask`` address (a scheduler, or ``local:N``) and connecting to it.
* ``tiles``: a frame split into tiles and put back together.
* ``scene_payload``: the scene as sent to the workers, and each worker's cache of renderers.
* ``render_farm``: frames and their tiles as tasks, assembled as they finish.
* ``solve_farm``: partitions of a query file as tasks, answers in input order.
* ``progress``: one progress bar over the futures of the whole cluster.

A task never depends on the worker it ran on: a tile or a partition whose worker dies is run
again elsewhere by the scheduler, and gives the same result.
"""

# The package itself imports no Dask, so that the command line can show this default cheaply.
# Long enough for a scheduler on another continent, short enough that a typo is noticed soon.
DEFAULT_TIMEOUT = 10.0
