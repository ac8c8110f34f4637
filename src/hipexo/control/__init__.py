"""hipexo.control"""
