<?xml version="1.0"?>
<robt name="typo"><link name="a"/></robt>
