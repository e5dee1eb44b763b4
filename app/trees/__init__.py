"""From text to a py_trees tree: the YAML reader's tree data and BT.CPP XML (`btcpp/`: reader, writer, and
the conversion to YAML) into one spec (`spec`), checked as it loads (`loader`, `control_args`, `values`:
parameters, ports and expressions), then built (`builder`) from control nodes (`nodes`) and our clock-aware
decorators (`decorators`); `schema` is the JSON Schema of tree files, `render` draws a spec.

It imports nothing else of app (it is the bottom room: run, view, fleet, sweep and cli build on it); below app
it uses skills (the registry of node types), world (diagnostics, YAML positions) and hal (the clock).
"""
