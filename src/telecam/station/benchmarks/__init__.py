"""The station's benchmarks that run a real ``telecam serve`` subprocess: the pieces they share
(:mod:`~telecam.station.benchmarks.served`) and the soak (``telecam station-soak``,
:mod:`~telecam.station.benchmarks.soak`, its sessions in :mod:`~telecam.station.benchmarks.soak_client`).
``telecam station-bench`` (:mod:`telecam.station.bench`) measures one Chromium tab on the same server."""
