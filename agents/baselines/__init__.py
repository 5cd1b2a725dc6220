"""Baseline agents: constraint fusion, random walk."""
