"""The paper's printed numbers as data (``paper.toml``); read them with :mod:`handeye.paper`."""
