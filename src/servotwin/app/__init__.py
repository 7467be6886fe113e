"""`servotwin app`: a page in the browser that shows a full servo beside its equivalent
mass-spring-damper, live, with the validity of the equivalence.

The logic lives in plain objects (explorer.Explorer and the modules it uses); page.py
binds them to Panel widgets and Bokeh plots and is the only module that imports Panel.
"""
