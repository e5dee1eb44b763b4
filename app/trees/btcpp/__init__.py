"""BehaviorTree.CPP v4 XML: read it into our tree model, write our trees as it, for Groot2.

- `xml_source`: parse XML keeping the line and column of every element and attribute;
- `catalog`: which BT.CPP node is which of ours, and how its ports become our arguments;
- `reader`: one `<BehaviorTree>` of a file becomes tree data the YAML loader checks and builds;
- `writer`: a YAML tree file (and the subtrees it includes) becomes one XML document with a
  `<TreeNodesModel>` declaring every skill it uses.
"""
