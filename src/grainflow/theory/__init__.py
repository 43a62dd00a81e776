"""grainflow.theory"""
