"""The compiled whole-body QP tick (C++ over Pinocchio and proxsuite, loaded with ctypes)."""
