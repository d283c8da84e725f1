"""The arm in three dimensions: bending in both planes, twist, an offset payload."""
