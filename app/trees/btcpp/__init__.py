"""BehaviorTree.CPP v4 XML: read it into our tree model as BT.CPP reads it, write our trees as it, for Groot2.

- `xml_source`: parse XML keeping the line and column of every element and attribute, and its comments;
- `tolerance`: what tinyxml2 (BT.CPP's parser) accepts and expat refuses, made readable to expat;
- `verify`: BT.CPP's own structure check of a file, with its reasons;
- `catalog`: which BT.CPP node is which of ours, and how its ports become our arguments;
- `reader`: one `<BehaviorTree>` of a file becomes tree data the YAML loader checks and builds;
- `writer`: a YAML tree file (and the subtrees it includes) becomes one XML document with a
  `<TreeNodesModel>` declaring every skill it uses;
- `to_yaml` (with `yaml_comments`): every tree of an XML file as YAML files, its comments kept.
"""
