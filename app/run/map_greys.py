"""The grey levels a floor's map is drawn in, the same on the web view's page (app/view/scene.py) and in
Foxglove (app/run/foxglove_encode.py): free floor white, walls dark, unknown light grey, as rviz draws a map."""

FREE, OCCUPIED, UNKNOWN = 255, 60, 205
