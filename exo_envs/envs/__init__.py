"""Gymnasium environments of exo-gym, one file per env version."""
