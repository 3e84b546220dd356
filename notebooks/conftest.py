"""nbval settings for the notebooks: stderr (warnings carry a per-run ipykernel path) is not compared."""


def pytest_collectstart(collector):
    if getattr(collector, "skip_compare", None) is not None:
        collector.skip_compare = collector.skip_compare + ("stderr",)
