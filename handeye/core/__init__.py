"""Foundations: rigid transforms named ``T_<src>2<dst>``, the ``check_*`` validators, the AX = XB metrics, and the console (one progress bar, reports 100 columns wide)."""
