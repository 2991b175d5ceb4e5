<scene version="3.0.0">
<default name="w" value="16"/>
<sensor type="thinlens"><float name="aperture_radius" value="0.05"/><float name="focus_distance" value="3"/><string name="fov_axis" value="diagonal"/><float name="fov" value="50"/>
<transform name="to_world"><lookat origin="0,1,4" target="0,0,0" up="0,1,0"/></transform>
<film type="hdrfilm"><integer name="width" value="$w"/><integer name="height" value="12"/><rfilter type="tent"/></film>
<sampler type="stratified"><integer name="sample_count" value="4"/></sampler></sensor>
<texture type="checkerboard" id="c"><rgb name="color0" value="0.1"/><rgb name="color1" value="0.9"/><transform name="to_uv"><scale value="4"/></transform></texture>
<bsdf type="diffuse" id="floor"><ref name="reflectance" id="c"/></bsdf>
<bsdf type="blendbsdf" id="mix"><float name="weight" value="0.3"/><bsdf type="roughplastic"><rgb name="diffuse_reflectance" value="0.2,0.4,0.8"/></bsdf><bsdf type="dielectric"><string name="int_ior" value="water"/></bsdf></bsdf>
<shape type="rectangle"><transform name="to_world"><rotate x="1" angle="-90"/><scale value="3"/></transform><ref id="floor" name="bsdf"/></shape>
<shape type="cylinder"><point name="p0" x="0" y="0" z="0"/><point name="p1" x="0" y="1" z="0"/><float name="radius" value="0.3"/><ref id="mix"/></shape>
<shape type="disk"><transform name="to_world"><translate y="2"/><rotate x="1" angle="90"/></transform><emitter type="area" name="emitter"><spectrum name="radiance" value="400:2, 700:4"/></emitter></shape>
<emitter type="spot"><transform name="to_world"><lookat origin="1,2,1" target="0,0,0"/></transform><float name="cutoff_angle" value="30"/></emitter>
<emitter type="constant"><rgb name="radiance" value="0.1"/></emitter>
<integrator type="bdpt"><integer name="max_depth" value="5"/></integrator>
</scene>
