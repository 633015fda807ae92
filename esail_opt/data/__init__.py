"""Package data of esail_opt: the compact OMNI2 1999-2018 hourly record (see ``omni2_1999_2018.json``)."""
