"""The figures' common style: matplotlib without a display (Agg), imported once here."""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

__all__ = ["plt"]
