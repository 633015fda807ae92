"""Physical models of the E-sail, written once for symbolic and numeric use."""
