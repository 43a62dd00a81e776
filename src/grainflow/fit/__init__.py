"""grainflow.fit"""
