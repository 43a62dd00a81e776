"""grainflow.report"""
