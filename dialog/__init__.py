"""Speech in and out, question asking (CORPP), and language that learns from conversation."""
