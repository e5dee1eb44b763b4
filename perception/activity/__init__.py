"""Recognising what people around the robot are doing (Section 9 of the paper): detections from the
body tracker (tracker.py, detection.py), their descriptors (descriptors.py, hon4d.py, nonvisual.py),
bags of words and the chi-squared SVM (model.py), and cross-validated kappa (evaluation.py)."""
