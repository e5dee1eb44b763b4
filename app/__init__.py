"""The application: mission and tree loading, the YAML -> py_trees builder, the runner, traces, the CLI."""
