"""What a YADE scene is made of: the materials of Tables 2 and 3 (materials), the bodies'
group masks (masks), engine lists, bonding and finding engines (bonds), and what the
quasi-static levers change in a scene (levers)."""
