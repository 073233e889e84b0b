"""Optimal control problems of both vehicles and their code generation."""
