"""Scenario input: the schema, contact scenarios, curving and bogie studies."""
