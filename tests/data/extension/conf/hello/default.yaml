# The settings of the stage hello_stage.HelloStage (its schema: HelloConfig in hello_stage.py).
greeting: hello
repeat: 2
