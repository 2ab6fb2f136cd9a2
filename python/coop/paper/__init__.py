"""The papers' own scenarios and reproductions (see docs/reproductions/)."""
